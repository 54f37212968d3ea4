# Shared by the byte-identity scripts (tests/sim/preset_outputs.sh,
# tests/cli/refactor_outputs.sh): source it, call hashes_begin "$@", append
# "<what> <kind> <file> <sha256>" lines to "$out" (hash_file helps), then
# hashes_finish. Usage of such a script:
#   SCRIPT SKYWATCH --write REF   record the hashes
#   SCRIPT SKYWATCH --check REF   compare (exit 1 on a difference)
# Sets bin (the executable), mode, ref, work (a temporary folder removed on
# exit) and out (the hashes of this run).
hashes_begin() {
  if [[ $# -ne 3 || ( "$2" != --write && "$2" != --check ) ]]; then
    echo "usage: $0 SKYWATCH --write|--check REF" >&2
    exit 2
  fi
  bin=$(realpath "$1")
  mode=$2
  ref=$3
  work=$(mktemp -d)
  trap 'rm -rf "$work"' EXIT
  out="$work/hashes"
  : >"$out"
}

hash_file() {  # what, kind, folder, file
  echo "$1 $2 $4 $(sha256sum "$3/$4" | cut -d' ' -f1)" >>"$out"
}

# --write copies the hashes to REF; --check verifies every line of REF and
# lists a line REF does not know (a new preset) as unchecked. A differing
# line of kind "input" means the simulator changed, not the code under test.
hashes_finish() {
  if [[ "$mode" == --write ]]; then
    cp "$out" "$ref"
    echo "wrote $(wc -l <"$ref") hashes to $ref"
    exit 0
  fi
  awk 'NR == FNR { now[$1 " " $2 " " $3] = $4; next }
       { key = $1 " " $2 " " $3; seen[key] = 1
         got = key in now ? now[key] : "missing"
         if (got != $4) {
           print "DIFFERS: " key " (reference " $4 ", now " got ")"
           bad = 1; if ($2 == "input") input = 1
         } }
       END { for (key in now) if (!(key in seen)) print "unchecked (not in the reference): " key
             if (input) print "an input differs: the simulator changed (tests/sim/preset_outputs.sh)"
             if (!bad) print "all " FNR " reference hashes match"
             exit bad }' "$out" "$ref"
}
