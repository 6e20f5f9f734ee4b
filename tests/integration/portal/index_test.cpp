// The index interface on both databases: the same behaviour from SQLite and PostgreSQL.
#include <armtrack/portal/index.hpp>

#include <filesystem>
#include <thread>

#include "backends.hpp"

namespace armtrack::portal::testing {
namespace {

class IndexBackends : public Backends {};

SessionSummary summary(const std::string& patient, const std::string& id, std::int64_t start) {
  SessionSummary s;
  s.patient = patient;
  s.session_id = id;
  s.store_key = start % 1000;
  s.t_start_ns = start;
  s.status = "complete";
  s.pattern = "circle";
  s.has_metrics = true;
  s.track = "smoothed";
  s.elbow_max_deg = 101.5;
  s.sparc = -1.75;
  s.ldlj = std::nan("");  // not computable: kept as such
  s.repetitions = 7;
  return s;
}

TEST_P(IndexBackends, accounts_patients_and_assignments) {
  ARMTRACK_SKIP_WITHOUT_SERVER();
  auto index = open_index(location());
  const auto id = index->add_account({0, "ann", Role::kClinician, "$argon2id$x", false, 5, 6});
  EXPECT_THROW(index->add_account({0, "ann", Role::kAdmin, "$argon2id$y", false, 5, 6}), IndexError);
  const auto a = index->account("ann");
  ASSERT_TRUE(a);
  EXPECT_EQ(a->id, id);
  EXPECT_EQ(a->role, Role::kClinician);
  EXPECT_EQ(index->account_by_id(id)->name, "ann");
  EXPECT_FALSE(index->account("bob"));
  index->set_password(id, "$argon2id$new", 77);
  index->set_disabled(id, true);
  EXPECT_EQ(index->account("ann")->password_phc, "$argon2id$new");
  EXPECT_TRUE(index->account("ann")->disabled);
  index->set_throttle_state(id, "3 0 0 1 2 3");
  EXPECT_EQ(index->throttle_state(id), "3 0 0 1 2 3");

  index->ensure_patient("P1", 1);
  index->ensure_patient("P1", 2);  // no second row
  index->ensure_patient("P2", 1);
  EXPECT_EQ(index->patients().size(), 2u);
  index->set_thresholds("P1", {5, 12.5, 0.3, 48});
  EXPECT_EQ(index->patient("P1")->thresholds.sessions_per_week, 5);
  EXPECT_DOUBLE_EQ(index->patient("P1")->thresholds.flexion_drop_deg, 12.5);
  index->assign(id, "P1");
  index->assign(id, "P1");
  EXPECT_TRUE(index->is_assigned(id, "P1"));
  EXPECT_FALSE(index->is_assigned(id, "P2"));
  EXPECT_EQ(index->assigned(id), std::vector<std::string>{"P1"});
  index->unassign(id, "P1");
  EXPECT_FALSE(index->is_assigned(id, "P1"));
}

TEST_P(IndexBackends, sessions_notes_and_web_sessions) {
  ARMTRACK_SKIP_WITHOUT_SERVER();
  auto index = open_index(location());
  index->ensure_patient("P1", 1);
  for (int i = 0; i < 5; ++i) index->upsert_session(summary("P1", "S" + std::to_string(i), 1000 + i * 100));
  auto s = summary("P1", "S2", 1200);
  s.elbow_max_deg = 90;
  index->upsert_session(s);  // an update, not a new row
  const auto all = index->sessions("P1");
  ASSERT_EQ(all.size(), 5u);
  EXPECT_EQ(all.front().session_id, "S4");  // newest first
  EXPECT_EQ(index->session("P1", "S2")->elbow_max_deg, 90);
  EXPECT_DOUBLE_EQ(index->session("P1", "S3")->sparc, -1.75);
  EXPECT_TRUE(std::isnan(index->session("P1", "S3")->ldlj));
  EXPECT_EQ(index->session("P1", "S3")->repetitions, 7);
  EXPECT_EQ(index->sessions("P1", 1250).size(), 2u);
  EXPECT_EQ(index->sessions("P1", INT64_MIN, 1).size(), 1u);
  EXPECT_EQ(index->count_sessions("P1", 1100), 4);
  EXPECT_FALSE(index->session("P2", "S2"));
  EXPECT_EQ(index->sync_marks().size(), 5u);

  index->add_note({0, "P1", "ann", 10, "first"});
  index->add_note({0, "P1", "bob", 20, "second, with 'quotes' and ; semicolons"});
  const auto notes = index->notes("P1");
  ASSERT_EQ(notes.size(), 2u);
  EXPECT_EQ(notes[0].text, "second, with 'quotes' and ; semicolons");

  const auto id = index->add_account({0, "ann", Role::kClinician, "x", false, 1, 1});
  index->add_web_session({"hash1", id, "csrf1", 100, 100, "10.0.0.1"});
  index->add_web_session({"hash2", id, "csrf2", 100, 100, "10.0.0.2"});
  index->touch_web_session("hash1", 500);
  EXPECT_EQ(index->web_session("hash1")->last_seen_ns, 500);
  EXPECT_EQ(index->web_session("hash2")->csrf, "csrf2");
  index->purge_web_sessions(200, 0);  // hash2 idle since 100
  EXPECT_FALSE(index->web_session("hash2"));
  index->delete_web_sessions_of(id);
  EXPECT_FALSE(index->web_session("hash1"));
}

TEST_P(IndexBackends, the_audit_log_chains_refuses_changes_and_takes_parallel_writers) {
  ARMTRACK_SKIP_WITHOUT_SERVER();
  const auto where = location();
  auto index = open_index(where);
  auto second = open_index(where);  // another portal process on the same database
  std::vector<std::thread> writers;
  for (int w = 0; w < 4; ++w)
    writers.emplace_back([&, w] {
      for (int i = 0; i < 25; ++i)
        (w % 2 ? *second : *index)
            .append_audit(
                {1'765'500'000'000'000'000 + i, "u" + std::to_string(w), "P1", "", "view", "ok", "::1"});
    });
  for (auto& t : writers) t.join();
  const auto c = verify_audit(*index);
  EXPECT_TRUE(c.ok) << c.why;
  EXPECT_EQ(c.rows, 100);
  const auto rows = index->audit_rows(98, 10);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].id, 99);
  EXPECT_EQ(rows[0].t_utc.substr(0, 11), "2025-12-12T");
}

// A libpq key=value string whose host is a socket directory has slashes in it: it is still
// PostgreSQL (a refused connection), never a SQLite file named after the string.
TEST(IndexLocation, a_keyword_string_with_a_socket_directory_is_postgresql_not_a_file) {
  store::testing::TempDir dir;
  const auto cwd = std::filesystem::current_path();
  std::filesystem::current_path(dir.path);
  const std::string where =
      "host=" + (dir.path / "no-server").string() + " port=1 dbname=x connect_timeout=2";
  EXPECT_THROW(open_index(where), IndexError);
  EXPECT_THROW(open_index("  dbname = x host=/nonexistent"), IndexError);
  std::filesystem::current_path(cwd);
  EXPECT_TRUE(std::filesystem::is_empty(dir.path)) << "a file was made for a PostgreSQL location";
  // A file whose name has '=' in it, in a directory, stays a file.
  auto sqlite = open_index((dir.path / "a=b.db").string());
  EXPECT_TRUE(std::filesystem::exists(dir.path / "a=b.db"));
}

INSTANTIATE_TEST_SUITE_P(Index, IndexBackends, ::testing::Values("sqlite", "postgresql"), backend_name);

}  // namespace
}  // namespace armtrack::portal::testing
