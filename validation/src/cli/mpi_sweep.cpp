// validate --mpi (mpi_sweep.hpp): rank 0 hands out the tasks of run_order, the ranks run them.
#include "mpi_sweep.hpp"

#include "commands.hpp"

#ifndef GRANVAL_HAVE_MPI

namespace granval::cli {

MpiSweep::MpiSweep() {
  throw UsageError(
      "--mpi: this granval was built without MPI (install the MPI packages of ci/packages.txt, "
      "libopenmpi-dev and openmpi-bin, and build again)");
}
MpiSweep::~MpiSweep() = default;
int MpiSweep::serve(const std::function<validation::HarnessOptions()>&) {
  return 2;
}
void MpiSweep::execute(const validation::Harness&, validation::Plan&) {}

}  // namespace granval::cli

#else

#include <fmt/format.h>
#include <mpi.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>

namespace granval::cli {

namespace gv = granval::validation;
using nlohmann::json;

namespace {

// Messages: a rank asks for work with kDone, carrying the results of its last task (none the
// first time); rank 0 answers with kTask, the next task's runs or {"stop": true}. Text (JSON).
constexpr int kDone = 1, kTask = 2;
constexpr int kGo = -1;  // rank 0's broadcast before the hand-out; anything else: stop, status

void send_text(const std::string& s, int dest, int tag) {
  MPI_Send(s.data(), static_cast<int>(s.size()), MPI_CHAR, dest, tag, MPI_COMM_WORLD);
}
std::string recv_text(int source, int tag) {
  MPI_Status st;
  MPI_Probe(source, tag, MPI_COMM_WORLD, &st);
  int n = 0;
  MPI_Get_count(&st, MPI_CHAR, &n);
  std::string s(static_cast<std::size_t>(n), '\0');
  MPI_Recv(s.data(), n, MPI_CHAR, st.MPI_SOURCE, tag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  return s;
}

}  // namespace

MpiSweep::MpiSweep() {
  int initialised = 0;
  MPI_Initialized(&initialised);
  if (!initialised)
    MPI_Init_thread(nullptr, nullptr, MPI_THREAD_MULTIPLE, &thread_level_);
  else
    MPI_Query_thread(&thread_level_);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
}

MpiSweep::~MpiSweep() {
  if (rank_ == 0 && !started_) {
    int stop = std::uncaught_exceptions() > 0 ? 2 : 0;
    MPI_Bcast(&stop, 1, MPI_INT, 0, MPI_COMM_WORLD);
  }
  MPI_Finalize();
}

int MpiSweep::serve(const std::function<gv::HarnessOptions()>& options) {
  // The same plan as rank 0's (same command line, same case files), made while rank 0 makes
  // and prints its own; an error is every run's (rank 0 has the same one and stops).
  std::optional<gv::Harness> h;
  std::optional<gv::Plan> plan;
  std::string cannot;
  try {
    h.emplace(options());
    plan = h->plan();
  } catch (const std::exception& e) {
    cannot = e.what();
  }
  int go = 0;
  MPI_Bcast(&go, 1, MPI_INT, 0, MPI_COMM_WORLD);
  if (go != kGo) return go;
  json done = {{"runs", json::array()}};
  for (;;) {
    send_text(done.dump(), 0, kDone);
    const json task = json::parse(recv_text(0, kTask));
    if (task.value("stop", false)) break;
    done["runs"] = json::array();
    for (const json& t : task.at("runs")) {
      const std::size_t i = t.at("i").get<std::size_t>();
      std::string error;
      double wall_s = 0.0;
      if (!cannot.empty()) {
        error = "cannot plan: " + cannot;
      } else if (i >= plan->runs.size() || plan->runs[i].key() != t.at("id").get<std::string>()) {
        error =
            "this rank plans other runs than rank 0 (are the case files the same on every "
            "machine?)";
      } else {
        gv::RunRecord& r = plan->runs[i];
        r.cpu_allowance_s = t.at("allowance").get<double>();
        h->execute_one(r);
        error = r.error, wall_s = r.wall_s;
        r.measurement.reset(), r.profiles.reset();
      }
      done["runs"].push_back({{"i", i}, {"error", error}, {"wall_s", wall_s}});
    }
  }
  return 0;
}

void MpiSweep::execute(const gv::Harness& h, gv::Plan& plan) {
  started_ = true;
  int go = kGo;
  MPI_Bcast(&go, 1, MPI_INT, 0, MPI_COMM_WORLD);
  std::vector<gv::RunRecord>& runs = plan.runs;
  const std::vector<std::vector<std::size_t> > tasks = gv::run_order(plan);

  // The hand-out and the progress lines, shared by rank 0's worker thread and its main thread.
  std::mutex mu;
  std::size_t next = 0, finished = 0;
  const auto planned = [](const gv::RunRecord& r) {
    if (!std::isfinite(r.estimate_cpu_s)) return 0.0;
    return r.cpu_allowance_s > 0 ? r.cpu_allowance_s : r.estimate_cpu_s;
  };
  double left = 0.0;
  for (const auto& r : runs) left += planned(r);
  const auto take = [&]() -> std::optional<std::size_t> {
    std::lock_guard<std::mutex> l(mu);
    if (next >= tasks.size()) return std::nullopt;
    return next++;
  };
  const auto say_start = [&](std::size_t i, int rank) {
    std::lock_guard<std::mutex> l(mu);
    std::fprintf(stderr, "[%zu/%zu] %s: start (rank %d)\n", i + 1, runs.size(),
                 runs[i].key().c_str(), rank);
  };
  const auto say_done = [&](std::size_t i, int rank) {
    std::lock_guard<std::mutex> l(mu);
    ++finished;
    left -= planned(runs[i]);
    std::fprintf(stderr, "[%zu/%zu done] %s: %s (rank %d, %.0f s)%s\n", finished, runs.size(),
                 runs[i].key().c_str(), runs[i].error.empty() ? "ok" : runs[i].error.c_str(), rank,
                 runs[i].wall_s,
                 left > 0 && finished < runs.size()
                     ? fmt::format(", ETA {:.0f} s", left / size_).c_str()
                     : "");
  };

  // Rank 0 runs tasks on a thread of its own while this thread answers the others; that needs
  // MPI_THREAD_MULTIPLE (a LAMMPS run makes MPI calls). Without it rank 0 only hands out.
  const bool local = size_ == 1 || thread_level_ >= MPI_THREAD_MULTIPLE;
  if (!local)
    std::fprintf(stderr,
                 "granval validate: --mpi: the MPI library gives no MPI_THREAD_MULTIPLE; "
                 "rank 0 only hands out runs\n");
  std::thread worker;
  if (local)
    worker = std::thread([&] {
      while (const auto t = take())
        for (std::size_t i : tasks[*t]) {
          say_start(i, 0);
          h.execute_one(runs[i]);
          say_done(i, 0);
        }
    });

  std::vector<bool> remote(runs.size(), false);
  for (int active = size_ - 1; active > 0;) {
    // Polled, not a blocking probe: OpenMPI's blocking calls spin, which would take a core from
    // the runs; a 10 ms answer is nothing beside a run.
    int flag = 0;
    MPI_Status st;
    MPI_Iprobe(MPI_ANY_SOURCE, kDone, MPI_COMM_WORLD, &flag, &st);
    if (!flag) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      continue;
    }
    const int from = st.MPI_SOURCE;
    const json done = json::parse(recv_text(from, kDone));
    for (const json& d : done.at("runs")) {
      const std::size_t i = d.at("i").get<std::size_t>();
      const std::string error = d.at("error").get<std::string>();
      runs[i].error = error.empty() ? "" : error + fmt::format(" (rank {})", from);
      runs[i].wall_s = d.at("wall_s").get<double>();
      remote[i] = true;
      say_done(i, from);
    }
    json task;
    if (const auto t = take()) {
      task["runs"] = json::array();
      for (std::size_t i : tasks[*t]) {
        task["runs"].push_back(
            {{"i", i}, {"id", runs[i].key()}, {"allowance", runs[i].cpu_allowance_s}});
        say_start(i, from);
      }
    } else {
      task["stop"] = true;
      --active;
    }
    send_text(task.dump(), from, kTask);
  }
  if (worker.joinable()) worker.join();

  // What the other ranks stored: read as validate --reuse-only reads it.
  gv::HarnessOptions ro = h.options();
  ro.mode = gv::RunMode::reuse_only;
  const gv::Harness reader(ro);
  for (std::size_t i = 0; i < runs.size(); ++i) {
    if (!remote[i] || !runs[i].error.empty()) continue;
    const double wall_s = runs[i].wall_s;
    reader.execute_one(runs[i]);
    if (!runs[i].error.empty())
      runs[i].error =
          "its rank stored it, but rank 0 cannot read it (the runs directory must be "
          "on a file system every rank sees): " +
          runs[i].error;
    runs[i].wall_s = wall_s;
  }
}

}  // namespace granval::cli

#endif
