# The browser calibration wizard (docs/calibration.md "Wizard"): the session
# that runs lamp-spot extraction and the extrinsic self-calibration on a
# flight, and its routes, which the application mounts into the HTTP core.
# It knows no site: the application hands it a CalibrationSite.
skywatch_library(wizard
  SOURCES calibration_api.cc calibration_boards.cc calibration_report.cc calibration_session.cc
  DEPS skywatch::events skywatch::http skywatch::calibration skywatch::display skywatch::io)
