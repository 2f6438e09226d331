#include "server/store/sqlite_open.hpp"

#include <string>

#include "server/store/sqlite_database.hpp"  // StoreError

namespace craterd {
namespace {

namespace fs = std::filesystem;

std::string Advice(const fs::path& path) {
  return "; restore it from a backup (docs/operations.md, \"Backups\"), or move it away (with its "
         "-wal and -shm files) to start with an empty store. craterd does not start over it: " +
         path.filename().string() + " is the record of every job";
}

bool NonEmpty(const fs::path& path) {
  std::error_code error;
  const auto size = fs::file_size(path, error);
  return !error && size > 0;
}

// The first row of a one-column query, or the error's message.
std::string FirstRow(sqlite3* db, const char* sql, bool* ok) {
  sqlite3_stmt* stmt = nullptr;
  *ok = false;
  if (sqlite3_prepare_v2(db, sql, -1, &stmt, nullptr) != SQLITE_OK) return sqlite3_errmsg(db);
  const int rc = sqlite3_step(stmt);
  std::string row;
  if (rc == SQLITE_ROW) {
    const auto* text = reinterpret_cast<const char*>(sqlite3_column_text(stmt, 0));
    row = text ? text : "";
    *ok = true;
  } else {
    row = sqlite3_errmsg(db);
  }
  sqlite3_finalize(stmt);
  return row;
}

}  // namespace

sqlite3* OpenStoreDatabase(const fs::path& path) {
  std::error_code error;
  if (fs::exists(path, error) && !NonEmpty(path) && !NonEmpty(path.string() + "-wal")) {
    throw StoreError(path.string() + ": the store is empty (0 bytes): truncated?" + Advice(path));
  }
  sqlite3* db = nullptr;
  if (sqlite3_open(path.c_str(), &db) != SQLITE_OK) {
    const std::string why = db ? sqlite3_errmsg(db) : "out of memory";
    sqlite3_close(db);
    throw StoreError("cannot open " + path.string() + ": " + why);
  }
  sqlite3_busy_timeout(db, 5000);
  bool ok = false;
  const std::string mode = FirstRow(db, "PRAGMA journal_mode=WAL", &ok);
  std::string problem = ok ? "" : "not a readable SQLite database (" + mode + ")";
  if (problem.empty()) {
    const std::string check = FirstRow(db, "PRAGMA quick_check", &ok);
    if (!ok || check != "ok") problem = "the store is damaged (quick_check: " + check + ")";
  }
  if (!problem.empty()) {
    sqlite3_close(db);
    throw StoreError(path.string() + ": " + problem + Advice(path));
  }
  return db;
}

}  // namespace craterd
