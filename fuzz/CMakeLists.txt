# libFuzzer targets (docs/reliability.md "Fuzzing"). Each reads one kind of
# foreign input and must only ever accept it or raise InputError: any other
# exception, crash, leak or undefined behaviour is a finding. Seeds in
# corpus/<name>/; `deploy/fuzz.sh NAME SECONDS` runs one, `deploy/fuzz.sh all
# SECONDS` each in turn.
skywatch_fuzzer(rig SOURCES rig_fuzzer.cc DEPS skywatch::io)
skywatch_fuzzer(csv SOURCES csv_fuzzer.cc DEPS skywatch::io)
skywatch_fuzzer(scenario SOURCES scenario_fuzzer.cc DEPS skywatch::sim)
skywatch_fuzzer(mavlink SOURCES mavlink_fuzzer.cc DEPS skywatch::guidance)
skywatch_fuzzer(candidate SOURCES candidate_fuzzer.cc DEPS skywatch::scaleout)
skywatch_fuzzer(http SOURCES http_fuzzer.cc DEPS skywatch::http)
skywatch_fuzzer(site_config SOURCES site_config_fuzzer.cc DEPS skywatch::app)
skywatch_fuzzer(export SOURCES export_fuzzer.cc DEPS skywatch::c2 skywatch::io)
skywatch_fuzzer(sapient SOURCES sapient_fuzzer.cc DEPS skywatch::c2)
