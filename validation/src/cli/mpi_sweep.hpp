// `mpirun -np P granval validate --mpi …` (issue 16, item 2): the runs of the plan spread over the
// ranks. Every rank parses the same command line; rank 0 plans, estimates and prints as
// validate does, then hands the tasks of run_order (largest estimated CPU first; a one-at-a-time
// method's runs in one task, so a rank never runs two LAMMPS runs at once) out one at a time to
// whichever rank asks, and runs tasks itself on a worker thread while its main thread answers the
// other ranks (MPI_THREAD_MULTIPLE: a LAMMPS run on that thread makes MPI calls on
// MPI_COMM_SELF). Each rank runs its runs through Harness::execute_one, which stores them in
// the runs directory (temporary name + rename); rank 0 then reads what the others stored, judges
// and writes the report as validate does. Results do not depend on P: a run is the same
// RunRecord with the same seed on any rank. A rank that dies loses its current run; the others'
// runs are stored, and the same command with --reuse runs only what is missing.
//
// Built without MPI (find_package(MPI) failed), constructing MpiSweep throws UsageError (exit 2).
#pragma once

#include <functional>

#include "granval/validation/harness.hpp"

namespace granval::cli {

class MpiSweep {
 public:
  MpiSweep();  // MPI_Init_thread (MPI_THREAD_MULTIPLE asked)
  // Rank 0: if execute() was never reached, tells the other ranks to stop (with status 0, or 2
  // while an exception is thrown). Then MPI_Finalize.
  ~MpiSweep();
  MpiSweep(const MpiSweep&) = delete;
  MpiSweep& operator=(const MpiSweep&) = delete;

  int rank() const { return rank_; }
  int size() const { return size_; }

  // A rank other than 0: wait for rank 0's go, make the plan with options(), run the runs rank
  // 0 hands out, until it says stop. Returns 0, or rank 0's status if it stopped before any run
  // (it prints the reason).
  int serve(const std::function<validation::HarnessOptions()>& options);
  // Rank 0: run every run of the (estimated) plan on the ranks; returns with every run executed
  // or its error recorded, as Harness::execute leaves them.
  void execute(const validation::Harness& h, validation::Plan& plan);

 private:
  int rank_ = 0, size_ = 1;
  int thread_level_ = 0;
  bool started_ = false;  // rank 0 has sent go or stop
};

}  // namespace granval::cli
