// The SQLite layer the job and study stores share: one connection opened with the same
// checks and pragmas (Database), prepared statements (Statement) and transactions that roll
// back unless committed (Transaction). Every error is a StoreError whose message starts with
// the store's prefix ("sqlite: " for jobs, "sqlite (studies): " for studies).
#pragma once

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>

struct sqlite3;
struct sqlite3_stmt;

namespace craterd {

class StoreError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Database {
 public:
  // OpenStoreDatabase (a damaged store is refused; WAL, 5 s busy timeout), then
  // synchronous=NORMAL: under WAL a commit survives a daemon crash, only a power cut may lose
  // the last ones.
  Database(const std::filesystem::path& path, std::string error_prefix);
  ~Database();
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;

  // Runs one or more statements without results.
  void Execute(const char* sql);
  bool HasColumn(const std::string& table, const std::string& column);

  sqlite3* handle() const { return db_; }
  // Throws StoreError(prefix + why).
  [[noreturn]] void Fail(const std::string& why) const;
  // The same with the connection's last error.
  [[noreturn]] void FailWithLastError() const;

 private:
  sqlite3* db_ = nullptr;
  std::string prefix_;
};

// A prepared statement with positional binds; finalized on scope exit.
class Statement {
 public:
  Statement(const Database& db, const std::string& sql);
  ~Statement();
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  Statement& Bind(const std::string& v);
  Statement& Bind(std::int64_t v);
  Statement& BindBlob(const std::string& v);
  Statement& BindNull();
  // True while there is a row.
  bool Step();
  std::int64_t Int(int column) const;
  bool IsNull(int column) const;
  std::string Text(int column) const;
  std::string Bytes(int column) const;
  // Rows changed by the last statement run on the connection.
  int Changes() const;

 private:
  const Database& db_;
  sqlite3_stmt* stmt_ = nullptr;
  int bound_ = 0;
};

// BEGIN IMMEDIATE; rolls back unless committed, so an exception never leaves a half-written
// change.
class Transaction {
 public:
  explicit Transaction(Database& db);
  ~Transaction();
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  void Commit();

 private:
  Database& db_;
  bool committed_ = false;
};

}  // namespace craterd
