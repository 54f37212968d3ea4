# db/: the appliance's SQLite store (docs/server.md). It only persists: no
# engine algorithms, no sockets.
find_package(SQLite3 REQUIRED)
skywatch_library(db
  SOURCES store.cc sha256.cc media_files.cc
  DEPS skywatch::core SQLite::SQLite3 Threads::Threads)
skywatch_test(db_test
  SOURCES store_test.cc incident_store_test.cc sha256_test.cc
  DEPS skywatch::db)
