// The dashboard's pieces on their own: session cookies, logins, the table of static files,
// config defaults, the shared event JSON and crater.json (the browser test, py_dashboard_browser,
// runs them together).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "crater/spec/crater_map_json.hpp"
#include "server/config/config.hpp"
#include "server/dashboard/access.hpp"
#include "server/dashboard/event_json_cache.hpp"
#include "server/dashboard/sessions.hpp"
#include "server/dashboard/static_pages.hpp"

namespace {

namespace fs = std::filesystem;
using craterd::dashboard::CookieValue;
using craterd::dashboard::Sessions;
using craterd::dashboard::StaticPages;

crater::server::Config TwoUsers() {
  return craterd::ParseConfig(
      "data_dir: \"d\"\n"
      "users { name: \"alice\" token: \"alice-token-0123456789\" }\n"
      "users { name: \"root\" token: \"root-token-0123456789\" admin: true }\n",
      "/", "/opt/crater/bin");
}

TEST(DashboardCookies, FindsTheSessionAmongOtherCookies) {
  httplib::Request req;
  req.headers.emplace("Cookie", "theme=dark; crater_session=abc123; crater_session_old=zzz");
  EXPECT_EQ(CookieValue(req, "crater_session"), "abc123");
  EXPECT_EQ(CookieValue(req, "theme"), "dark");
  EXPECT_EQ(CookieValue(req, "crater"), "");
  httplib::Request none;
  EXPECT_EQ(CookieValue(none, "crater_session"), "");
}

TEST(DashboardSessions, ATokenBuysASessionUntilLogout) {
  const auto config = TwoUsers();
  Sessions sessions(config, std::chrono::hours(1));
  EXPECT_FALSE(sessions.Login("not-a-token-of-anyone"));
  const auto alice = sessions.Login("alice-token-0123456789");
  const auto again = sessions.Login("alice-token-0123456789");
  ASSERT_TRUE(alice && again);
  EXPECT_EQ(alice->size(), 64u);
  EXPECT_NE(*alice, *again) << "every login gets its own random id";
  ASSERT_NE(sessions.UserOf(*alice), nullptr);
  EXPECT_EQ(sessions.UserOf(*alice)->name(), "alice");
  EXPECT_EQ(sessions.UserOf("alice-token-0123456789"), nullptr) << "a token is not a session id";
  sessions.Logout(*alice);
  EXPECT_EQ(sessions.UserOf(*alice), nullptr);
  EXPECT_NE(sessions.UserOf(*again), nullptr) << "logging out ends only that session";
}

TEST(DashboardSessions, AnExpiredSessionIsRefused) {
  const auto config = TwoUsers();
  Sessions sessions(config, std::chrono::seconds(0));
  const auto id = sessions.Login("root-token-0123456789");
  ASSERT_TRUE(id);
  EXPECT_EQ(sessions.UserOf(*id), nullptr);
}

TEST(DashboardStaticPages, ServesOnlyPlainNamesOfItsDirectory) {
  const fs::path dir = fs::temp_directory_path() / ("crater-pages-" + std::to_string(::getpid()));
  fs::create_directories(dir / "sub");
  std::ofstream(dir / "index.html") << "<p>hi</p>";
  std::ofstream(dir / "app.js") << "1;";
  std::ofstream(dir / "Secret.txt") << "no";
  std::ofstream(dir / "sub" / "inner.js") << "no";
  std::ofstream(dir / "chart.js") << "chart";
  const StaticPages pages(dir, dir / "chart.js");
  ASSERT_NE(pages.Find("index.html"), nullptr);
  EXPECT_EQ(pages.Find("index.html")->content_type, "text/html; charset=utf-8");
  EXPECT_EQ(pages.Find("app.js")->body, "1;");
  EXPECT_EQ(pages.Find("chart.min.js")->body, "chart");
  EXPECT_EQ(pages.Find("Secret.txt"), nullptr);
  EXPECT_EQ(pages.Find("sub/inner.js"), nullptr);
  EXPECT_EQ(pages.Find("../index.html"), nullptr);
  EXPECT_THROW(StaticPages(dir / "missing", dir / "chart.js"), std::runtime_error);
  EXPECT_THROW(StaticPages(dir, dir / "missing.js"), std::runtime_error);
  fs::remove_all(dir);
}

TEST(DashboardConfig, OffByDefaultWithDefaultsFilledIn) {
  const auto config = TwoUsers();
  EXPECT_EQ(config.dashboard().listen_address(), "");
  EXPECT_EQ(config.dashboard().static_dir(), "/opt/crater/share/crater/dashboard");
  EXPECT_EQ(config.dashboard().chart_js(), "/usr/share/javascript/chart.js/chart.min.js");
  EXPECT_EQ(config.dashboard().max_event_streams(), 32);
  EXPECT_THROW(craterd::ParseConfig("data_dir: \"d\" dashboard { events_per_stream: -1 }\n"
                                    "users { name: \"a\" token: \"a-token-0123456789\" }",
                                    "/", "/"),
               craterd::ConfigError);
}

crater::v1::JobEvent ProgressEvent(std::uint64_t seq) {
  crater::v1::JobEvent event;
  event.set_seq(seq);
  event.mutable_progress()->set_step(static_cast<std::int64_t>(seq) * 100);
  return event;
}

TEST(DashboardEventJson, StreamsOfOneJobShareOnePrintedCopy) {
  craterd::dashboard::EventJsonCache cache;
  const auto first = cache.Json("job-a", ProgressEvent(1));
  EXPECT_NE(first->find("\"step\":\"100\""), std::string::npos) << *first;
  EXPECT_EQ(cache.Json("job-a", ProgressEvent(1)), first) << "the same copy, not printed again";
  EXPECT_NE(cache.Json("job-b", ProgressEvent(1)), first) << "another job's seq 1 is another event";
  EXPECT_NE(cache.Json("job-a", ProgressEvent(2)), first);
}

TEST(DashboardEventJson, TheOldestGoFirstPastTheByteBound) {
  craterd::dashboard::EventJsonCache cache(1);  // room for one event at a time
  const auto one = cache.Json("job", ProgressEvent(1));
  const auto two = cache.Json("job", ProgressEvent(2));
  EXPECT_EQ(cache.Json("job", ProgressEvent(2)), two) << "the newest stays";
  const auto again = cache.Json("job", ProgressEvent(1));
  EXPECT_NE(again, one) << "the oldest was dropped and is printed anew";
  EXPECT_EQ(*again, *one);
}

TEST(CraterMapJson, EmptyCellsAreNullAndTheGridIsDescribed) {
  crater::HeightMaps maps;
  maps.grid = crater::Grid2D{2, 1, -0.01, -0.005, 0.01};
  maps.initial = {0.0, NAN};
  maps.final = {-0.002, 0.001};
  crater::CraterProfile profile{{0.005}, {-0.0015}};
  const std::string json = crater::crater_map_json(maps, profile);
  EXPECT_NE(json.find("\"nx\": 2, \"nz\": 1"), std::string::npos) << json;
  EXPECT_NE(json.find("\"height_change_m\": [-0.002,null]"), std::string::npos) << json;
  EXPECT_NE(json.find("\"radius_m\": [0.005]"), std::string::npos) << json;
}

}  // namespace
