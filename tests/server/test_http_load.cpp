// Bounded load: 32 concurrent pollers for 15 s while 2 simulations run. Zero errors allowed;
// p50/p99 latency is printed.
#include "live_service.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <mutex>

using namespace sphdrop;
using namespace sphdrop::testing;

TEST_CASE("32 pollers for 15 s while 2 jobs run: zero errors", "[http][load]") {
  LiveService svc;  // 2 workers, 1 thread each, default HTTP pool (32) and keep-alive (1 s)
  auto c = svc.client();
  const json run = {{"initial", {{"lattice", {30, 30}}}},
                    {"time", {{"steps", 1000000}}},
                    {"output", {{"energy_every", 20}, {"snapshot_every", 0}, {"checkpoint_every", 0}}}};
  const std::string a = submit(c, run), b = submit(c, run);
  REQUIRE(wait_status(c, a, {"running"}, 30)["status"] == "running");
  REQUIRE(wait_status(c, b, {"running"}, 30)["status"] == "running");
  const long step_before = parse_body(c.Get(("/jobs/" + a).c_str()))["sim"].value("step", 0L);

  const int pollers = 32;
  const double seconds = 15.0;
  std::atomic<long> errors{0};
  std::mutex m;
  std::vector<double> latencies_ms;
  std::vector<std::string> first_errors;
  const auto end = Clock::now() + std::chrono::duration<double>(seconds);
  std::vector<std::thread> threads;
  for (int t = 0; t < pollers; ++t)
    threads.emplace_back([&, t] {
      httplib::Client cl("127.0.0.1", svc.port());
      cl.set_keep_alive(t % 2 == 0);  // half reuse connections, half connect per request
      cl.set_connection_timeout(5);
      cl.set_read_timeout(10);
      std::vector<double> mine;
      for (long i = 0; Clock::now() < end; ++i) {
        const std::string path = i % 10 == 9 ? "/jobs?limit=5"
                                 : i % 10 == 8 ? "/jobs/" + a + "/outputs"
                                               : "/jobs/" + (i % 2 ? a : b);
        const auto t0 = Clock::now();
        auto r = cl.Get(path.c_str());
        const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
        bool ok = r && r->status == 200 && !r->body.empty() && r->body.front() == '{';
        if (!ok) {
          ++errors;
          std::lock_guard<std::mutex> lock(m);
          if (first_errors.size() < 5)
            first_errors.push_back(path + ": " + (r ? std::to_string(r->status) : httplib::to_string(r.error())));
        }
        mine.push_back(ms);
        std::this_thread::sleep_for(std::chrono::milliseconds(5));  // a busy, not a hostile, client
      }
      std::lock_guard<std::mutex> lock(m);
      latencies_ms.insert(latencies_ms.end(), mine.begin(), mine.end());
    });
  for (auto& th : threads) th.join();

  std::sort(latencies_ms.begin(), latencies_ms.end());
  auto pct = [&](double p) {
    return latencies_ms.empty() ? 0.0
                                : latencies_ms[std::min(latencies_ms.size() - 1,
                                                        static_cast<size_t>(p * latencies_ms.size()))];
  };
  const long step_after = parse_body(c.Get(("/jobs/" + a).c_str()))["sim"].value("step", 0L);
  std::printf("load: %d pollers, %.0f s, %zu requests (%.0f/s), %ld errors, latency p50 %.2f ms, "
              "p99 %.2f ms, max %.2f ms; job advanced %ld steps meanwhile\n",
              pollers, seconds, latencies_ms.size(), latencies_ms.size() / seconds, errors.load(),
              pct(0.50), pct(0.99), latencies_ms.empty() ? 0.0 : latencies_ms.back(),
              step_after - step_before);
  std::fflush(stdout);
  for (const auto& e : first_errors) UNSCOPED_INFO(e);
  CHECK(errors == 0);
  CHECK(latencies_ms.size() > 1000);
  CHECK(step_after > step_before);  // the simulations kept running under load
  for (const auto& id : {a, b}) {
    auto d = c.Delete(("/jobs/" + id).c_str());
    REQUIRE(d);
    CHECK(d->status == 200);
  }
  CHECK(wait_status(c, a, {"dismissed"}, 3)["status"] == "dismissed");
  CHECK(wait_status(c, b, {"dismissed"}, 3)["status"] == "dismissed");
  CHECK(c.Get("/health")->status == 200);
}
