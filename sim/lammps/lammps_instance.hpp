// One serial LAMMPS instance in this process with the granval styles registered, and the model
// set-up shared by the method (lammps_sim.cpp) and its test tools (lammps_tools.cpp).
//
// This header includes LAMMPS headers: include it only from sim/lammps/*.cpp (DESIGN pitfall).
#pragma once

#include <mpi.h>

#include <cstdio>
#include <stdexcept>
#include <string>

#include "fix_wall_thermal.hpp"
#include "lammps.h"
#define LAMMPS_LIB_MPI  // lammps_open with a communicator
#include "library.h"
#include "modify.h"

namespace granval::sim::lammps {

// A number as LAMMPS input, to full precision.
inline std::string num(double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

// Every LAMMPS run is serial, on MPI_COMM_SELF: under `mpirun … granval validate --mpi` each
// rank runs whole runs of its own (the thermal-wall fix assumes one rank), never one run over
// MPI_COMM_WORLD (lammps_open_no_mpi's communicator, on which every rank would have to join the
// run). lammps_mpi_init initialises MPI if nobody has (a plain granval process; under --mpi
// granval has, with MPI_THREAD_MULTIPLE).
class Instance {
 public:
  Instance() {
    const char* args[] = {"granval", "-log", "none", "-screen", "none", "-nocite"};
    int argc = static_cast<int>(std::size(args));
    lammps_mpi_init();
    void* h = lammps_open(argc, const_cast<char**>(args), MPI_COMM_SELF, nullptr);
    if (h == nullptr) throw std::runtime_error("lammps: could not create a LAMMPS instance");
    lmp_ = static_cast<LAMMPS_NS::LAMMPS*>(h);
    register_styles(lmp_);
  }
  ~Instance() { lammps_close(lmp_); }
  Instance(const Instance&) = delete;
  Instance& operator=(const Instance&) = delete;

  // Runs one input line; LAMMPS errors become std::runtime_error naming the command.
  void cmd(const std::string& line) {
    lammps_command(lmp_, line.c_str());
    if (lammps_has_error(lmp_)) {
      char msg[1024];
      lammps_get_last_error_message(lmp_, msg, sizeof msg);
      throw std::runtime_error("lammps: '" + line + "' failed: " + msg);
    }
  }
  LAMMPS_NS::LAMMPS* operator->() const { return lmp_; }
  LAMMPS_NS::LAMMPS* get() const { return lmp_; }

  template <class T>
  T* fix(const std::string& id) const {
    const int i = lmp_->modify->find_fix(id);
    return i < 0 ? nullptr : dynamic_cast<T*>(lmp_->modify->fix[i]);
  }

 private:
  LAMMPS_NS::LAMMPS* lmp_ = nullptr;
};

// Common set-up: granular spheres (d = 3) or disks (d = 2, `dimension 2`: z periodic and of
// no physical extent, every z coordinate, velocity and force 0).
void sphere_model(Instance& L, const std::string& boundary, double x0, double x1, double y0,
                  double y1, double z0, double z1, int d = 3);
// Diameter sigma and mass 1: for spheres through the density 6/(π σ³); for disks directly
// (the moment of inertia does not matter: smooth particles feel no torque).
void set_spheres(Instance& L, double sigma, int d = 3);
// pair gran/hooke with restitution α and contact time t_c (hooke_contact), smooth spheres.
void hooke_pair(Instance& L, double alpha, double t_c);

}  // namespace granval::sim::lammps
