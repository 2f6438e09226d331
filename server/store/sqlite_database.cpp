#include "server/store/sqlite_database.hpp"

#include <sqlite3.h>

#include <utility>

#include "server/store/sqlite_open.hpp"

namespace craterd {

Database::Database(const std::filesystem::path& path, std::string error_prefix)
    : db_(OpenStoreDatabase(path)), prefix_(std::move(error_prefix)) {
  try {
    Execute("PRAGMA synchronous=NORMAL;");
  } catch (...) {
    sqlite3_close(db_);
    throw;
  }
}

Database::~Database() { sqlite3_close(db_); }

void Database::Execute(const char* sql) {
  char* error = nullptr;
  if (sqlite3_exec(db_, sql, nullptr, nullptr, &error) != SQLITE_OK) {
    const std::string why = error ? error : "unknown error";
    sqlite3_free(error);
    Fail(why);
  }
}

bool Database::HasColumn(const std::string& table, const std::string& column) {
  Statement s(*this, "SELECT COUNT(*) FROM pragma_table_info(?) WHERE name = ?");
  s.Bind(table).Bind(column);
  return s.Step() && s.Int(0) > 0;
}

void Database::Fail(const std::string& why) const { throw StoreError(prefix_ + why); }

void Database::FailWithLastError() const { Fail(sqlite3_errmsg(db_)); }

Statement::Statement(const Database& db, const std::string& sql) : db_(db) {
  if (sqlite3_prepare_v2(db.handle(), sql.c_str(), -1, &stmt_, nullptr) != SQLITE_OK)
    db_.FailWithLastError();
}

Statement::~Statement() { sqlite3_finalize(stmt_); }

Statement& Statement::Bind(const std::string& v) {
  sqlite3_bind_text(stmt_, ++bound_, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT);
  return *this;
}

Statement& Statement::Bind(std::int64_t v) {
  sqlite3_bind_int64(stmt_, ++bound_, v);
  return *this;
}

Statement& Statement::BindBlob(const std::string& v) {
  sqlite3_bind_blob(stmt_, ++bound_, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT);
  return *this;
}

Statement& Statement::BindNull() {
  sqlite3_bind_null(stmt_, ++bound_);
  return *this;
}

bool Statement::Step() {
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc != SQLITE_DONE) db_.FailWithLastError();
  return false;
}

std::int64_t Statement::Int(int column) const { return sqlite3_column_int64(stmt_, column); }

bool Statement::IsNull(int column) const {
  return sqlite3_column_type(stmt_, column) == SQLITE_NULL;
}

std::string Statement::Text(int column) const {
  const auto* text = reinterpret_cast<const char*>(sqlite3_column_text(stmt_, column));
  return text ? std::string(text, static_cast<std::size_t>(sqlite3_column_bytes(stmt_, column)))
              : "";
}

std::string Statement::Bytes(int column) const {
  const auto* data = static_cast<const char*>(sqlite3_column_blob(stmt_, column));
  return data ? std::string(data, static_cast<std::size_t>(sqlite3_column_bytes(stmt_, column)))
              : "";
}

int Statement::Changes() const { return sqlite3_changes(db_.handle()); }

Transaction::Transaction(Database& db) : db_(db) { db_.Execute("BEGIN IMMEDIATE"); }

Transaction::~Transaction() {
  if (!committed_) sqlite3_exec(db_.handle(), "ROLLBACK", nullptr, nullptr, nullptr);
}

void Transaction::Commit() {
  db_.Execute("COMMIT");
  committed_ = true;
}

}  // namespace craterd
