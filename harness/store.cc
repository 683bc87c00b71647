#include "store.h"

#include <sqlite3.h>

#include <cerrno>
#include <chrono>
#include <stdexcept>
#include <thread>

namespace equivbench {

std::map<std::string, std::string> EpisodeRow::scene() const {
  std::map<std::string, std::string> out;
  if (info.contains("scene") && info["scene"].is_object())
    for (const auto& [k, v] : info["scene"].items()) out[k] = v.is_string() ? v.get<std::string>() : v.dump();
  return out;
}

namespace {

constexpr int kStoreSchemaVersion = 1;

const char* kSchema = R"sql(
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS runs (
  id INTEGER PRIMARY KEY AUTOINCREMENT,
  started TEXT NOT NULL,
  finished TEXT,
  outcome TEXT,
  git_revision TEXT, harness_version TEXT, host TEXT, cores INTEGER, command TEXT,
  context TEXT NOT NULL            -- JSON: every plugin and library version, study file, profile
);
CREATE TABLE IF NOT EXISTS cells (
  key TEXT PRIMARY KEY,
  stage TEXT NOT NULL, task TEXT, method TEXT, setup TEXT, seed INTEGER,
  status TEXT NOT NULL CHECK (status IN ('done', 'failed')),
  reason TEXT, wall_s REAL,
  spec TEXT NOT NULL, outputs TEXT,
  run_id INTEGER REFERENCES runs(id), finished TEXT NOT NULL
);
CREATE TABLE IF NOT EXISTS episodes (
  cell_key TEXT NOT NULL REFERENCES cells(key),
  episode INTEGER NOT NULL,
  reward REAL, steps INTEGER, wall_s REAL,   -- NULL: never ran or its cell failed
  failure TEXT,
  info TEXT,
  PRIMARY KEY (cell_key, episode)
);
)sql";

// "<file>: sqlite: <message>", and for a full disk the words a user searches for: SQLite reports
// ENOSPC as SQLITE_FULL ("database or disk is full") or as an I/O error with errno ENOSPC.
[[noreturn]] void throw_sqlite(sqlite3* db, const char* message = nullptr) {
  const char* file = sqlite3_db_filename(db, "main");
  std::string what =
      std::string(file && *file ? file : "results store") + ": sqlite: " + (message ? message : sqlite3_errmsg(db));
  const int code = sqlite3_extended_errcode(db);
  if ((code & 0xff) == SQLITE_FULL || sqlite3_system_errno(db) == ENOSPC) what += " (no space left on device)";
  throw std::runtime_error(what);
}

class Statement {
 public:
  Statement(sqlite3* db, const char* sql) : db_(db) {
    if (sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr) != SQLITE_OK) throw_sqlite(db);
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement& text(int i, const std::string& v) {
    sqlite3_bind_text(stmt_, i, v.c_str(), -1, SQLITE_TRANSIENT);
    return *this;
  }
  Statement& integer(int i, long long v) {
    sqlite3_bind_int64(stmt_, i, v);
    return *this;
  }
  Statement& real(int i, std::optional<double> v) {
    v ? sqlite3_bind_double(stmt_, i, *v) : sqlite3_bind_null(stmt_, i);
    return *this;
  }
  Statement& opt_int(int i, std::optional<int> v) {
    v ? sqlite3_bind_int64(stmt_, i, *v) : sqlite3_bind_null(stmt_, i);
    return *this;
  }
  bool step() {
    int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    throw_sqlite(db_);
  }
  std::string col_text(int i) const {
    auto p = sqlite3_column_text(stmt_, i);
    return p ? reinterpret_cast<const char*>(p) : "";
  }
  bool col_null(int i) const { return sqlite3_column_type(stmt_, i) == SQLITE_NULL; }
  double col_real(int i) const { return sqlite3_column_double(stmt_, i); }
  long long col_int(int i) const { return sqlite3_column_int64(stmt_, i); }

 private:
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
};

std::string now_utc() {
  char buf[32];
  std::time_t t = std::time(nullptr);
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

nlohmann::json parse_or_empty(const std::string& text) {
  if (text.empty()) return nlohmann::json::object();
  return nlohmann::json::parse(text, nullptr, false);
}

}  // namespace

ResultsStore::ResultsStore(const std::string& path) : path_(path) {
  if (sqlite3_open(path.c_str(), &db_) != SQLITE_OK) {
    std::string why = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    db_ = nullptr;
    throw std::runtime_error(path + ": cannot open results store: " + why);
  }
  sqlite3_busy_timeout(db_, 10000);
  try {
    // WAL + synchronous NORMAL: a crash never corrupts committed rows. Two runs that start at once on a
    // fresh results root both set the new file up, and switching it to WAL takes a lock that SQLite's busy
    // handler does not wait for ("database is locked" at once): the set-up, idempotent, is retried as long
    // as the busy timeout would have waited.
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (true) {
      try {
        exec("PRAGMA journal_mode=WAL; PRAGMA synchronous=NORMAL; PRAGMA foreign_keys=ON;");
        exec(kSchema);
        break;
      } catch (const std::exception&) {
        const int code = sqlite3_errcode(db_) & 0xff;
        if ((code != SQLITE_BUSY && code != SQLITE_LOCKED) || std::chrono::steady_clock::now() > deadline) throw;
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
    }
    Statement get(db_, "SELECT value FROM meta WHERE key = 'schema_version'");
    if (get.step()) {
      if (std::stoi(get.col_text(0)) != kStoreSchemaVersion)
        throw std::runtime_error(path + ": results store schema version " + get.col_text(0) + ", this build uses " +
                                 std::to_string(kStoreSchemaVersion));
    } else {
      Statement put(db_, "INSERT OR IGNORE INTO meta (key, value) VALUES ('schema_version', ?)");  // two at once
      put.text(1, std::to_string(kStoreSchemaVersion)).step();
    }
  } catch (const std::exception& e) {
    sqlite3_close(db_);
    db_ = nullptr;
    std::string msg = e.what();
    throw std::runtime_error(msg.find(path) != std::string::npos ? msg : path + ": " + msg);
  }
}

ResultsStore::~ResultsStore() { sqlite3_close(db_); }

void ResultsStore::exec(const std::string& sql) {
  char* err = nullptr;
  if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
    const std::string msg = err ? err : "unknown error";
    sqlite3_free(err);
    throw_sqlite(db_, msg.c_str());
  }
}

long long ResultsStore::begin_run(const nlohmann::json& ctx) {
  Statement s(db_,
              "INSERT INTO runs (started, git_revision, harness_version, host, cores, command, context) "
              "VALUES (?, ?, ?, ?, ?, ?, ?)");
  s.text(1, ctx.value("date", now_utc()))
      .text(2, ctx.value("git_revision", ""))
      .text(3, ctx.value("harness_version", ""))
      .text(4, ctx.value("host", ""))
      .integer(5, ctx.value("cores", 0))
      .text(6, ctx.value("command", ""))
      .text(7, ctx.dump())
      .step();
  return sqlite3_last_insert_rowid(db_);
}

void ResultsStore::end_run(long long run_id, const std::string& outcome) {
  Statement s(db_, "UPDATE runs SET finished = ?, outcome = ? WHERE id = ?");
  s.text(1, now_utc()).text(2, outcome).integer(3, run_id).step();
}

nlohmann::json ResultsStore::first_context() const {
  Statement s(db_, "SELECT context FROM runs ORDER BY id LIMIT 1");
  return s.step() ? parse_or_empty(s.col_text(0)) : nlohmann::json::object();
}

void ResultsStore::commit_cell(const CellRow& c, const std::vector<EpisodeRow>& episodes) {
  exec("BEGIN IMMEDIATE");
  try {
    Statement del(db_, "DELETE FROM episodes WHERE cell_key = ?");
    del.text(1, c.key).step();
    Statement put(db_,
                  "INSERT OR REPLACE INTO cells (key, stage, task, method, setup, seed, status, reason, wall_s, spec, "
                  "outputs, run_id, finished) VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?)");
    put.text(1, c.key).text(2, c.stage).text(3, c.task).text(4, c.method).text(5, c.setup).integer(6, c.seed);
    put.text(7, c.status)
        .text(8, c.reason)
        .real(9, c.wall_s)
        .text(10, to_document(c.spec).dump())
        .text(11, c.outputs.dump());
    if (c.run_id > 0) put.integer(12, c.run_id);  // else NULL: a cell committed outside a run (tests, merge)
    put.text(13, now_utc()).step();
    for (const auto& e : episodes) {
      Statement ep(
          db_, "INSERT INTO episodes (cell_key, episode, reward, steps, wall_s, failure, info) VALUES (?,?,?,?,?,?,?)");
      ep.text(1, c.key).integer(2, e.episode).real(3, e.reward).opt_int(4, e.steps).real(5, e.wall_s);
      ep.text(6, e.failure).text(7, e.info.dump()).step();
    }
    exec("COMMIT");
  } catch (...) {
    // a failed statement may already have rolled the transaction back (SQLITE_FULL does)
    if (!sqlite3_get_autocommit(db_)) sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
}

static CellRow read_cell(const Statement& s) {
  CellRow c;
  c.key = s.col_text(0);
  c.stage = s.col_text(1);
  c.task = s.col_text(2);
  c.method = s.col_text(3);
  c.setup = s.col_text(4);
  c.seed = static_cast<int>(s.col_int(5));
  c.status = s.col_text(6);
  c.reason = s.col_text(7);
  c.wall_s = s.col_real(8);
  try {
    c.spec = spec_from_document(parse_or_empty(s.col_text(9)));
  } catch (const std::exception&) {  // a row of another schema: its columns still label it
    parse_stage(c.stage, &c.spec.stage);
  }
  c.outputs = parse_or_empty(s.col_text(10));
  c.run_id = s.col_int(11);
  return c;
}

static const char* kCellColumns =
    "SELECT key, stage, task, method, setup, seed, status, reason, wall_s, spec, outputs, run_id FROM cells";

std::optional<CellRow> ResultsStore::cell(const std::string& key) const {
  Statement s(db_, (std::string(kCellColumns) + " WHERE key = ?").c_str());
  s.text(1, key);
  if (!s.step()) return std::nullopt;
  return read_cell(s);
}

std::vector<CellRow> ResultsStore::cells() const {
  Statement s(db_, (std::string(kCellColumns) + " ORDER BY stage, task, method, setup, seed").c_str());
  std::vector<CellRow> out;
  while (s.step()) out.push_back(read_cell(s));
  return out;
}

std::vector<EpisodeRow> ResultsStore::episodes(const std::string& cell_key) const {
  Statement s(db_,
              "SELECT episode, reward, steps, wall_s, failure, info FROM episodes WHERE cell_key = ? ORDER BY episode");
  s.text(1, cell_key);
  std::vector<EpisodeRow> out;
  while (s.step()) {
    EpisodeRow e;
    e.cell_key = cell_key;
    e.episode = static_cast<int>(s.col_int(0));
    if (!s.col_null(1)) e.reward = s.col_real(1);
    if (!s.col_null(2)) e.steps = static_cast<int>(s.col_int(2));
    if (!s.col_null(3)) e.wall_s = s.col_real(3);
    e.failure = s.col_text(4);
    e.info = parse_or_empty(s.col_text(5));
    out.push_back(e);
  }
  return out;
}

long long ResultsStore::count_episode_rows() const {
  Statement s(db_, "SELECT COUNT(*) FROM episodes");
  s.step();
  return s.col_int(0);
}

}  // namespace equivbench
