// Opening one of the daemon's SQLite stores (jobs.sqlite, studies.sqlite) at start. A damaged
// store is refused, naming the file, instead of being served or silently replaced by a new
// one: an existing file of 0 bytes without a write-ahead log beside it (a truncated store;
// a new store is only made where there is no file), a file that is not a SQLite database, or
// one whose `PRAGMA quick_check` finds damage.
#pragma once

#include <sqlite3.h>

#include <filesystem>

namespace craterd {

// The open connection in WAL mode with a 5 s busy timeout; throws StoreError (sqlite_database.hpp).
sqlite3* OpenStoreDatabase(const std::filesystem::path& path);

}  // namespace craterd
