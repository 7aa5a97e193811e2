// The one file that includes mpi.h (see sweep_mpi.h). PHOTIC_WITH_MPI is defined for this
// file alone, by cli/CMakeLists.txt, when MPI was found and not turned off.
#include "cli/sweep_mpi.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <thread>

#include "core/error.h"

#ifdef PHOTIC_WITH_MPI
#include <mpi.h>
#endif

namespace photic::cli {

namespace {

// Set by OpenMPI's mpirun, MPICH's and Intel's mpiexec (Hydra), and PMIx launchers (srun).
bool underLauncher() { return std::getenv("OMPI_COMM_WORLD_SIZE") || std::getenv("PMI_SIZE") || std::getenv("PMIX_RANK"); }

[[noreturn]] void refuse(int rank, const std::string& message) {
  if (rank == 0) throw InputError(message);
  std::exit(2);  // rank 0 says it, once
}

#ifndef PHOTIC_WITH_MPI
// -1 when the variable is not set or not a number.
int envInt(const char* name) {
  const char* v = std::getenv(name);
  if (!v || !*v) return -1;
  char* end = nullptr;
  const long x = std::strtol(v, &end, 10);
  return *end == '\0' && x >= 0 && x < (1 << 30) ? int(x) : -1;
}

int launcherRank() {
  for (const char* name : {"OMPI_COMM_WORLD_RANK", "PMI_RANK", "PMIX_RANK"})
    if (envInt(name) >= 0) return envInt(name);
  return 0;
}

// -1 when the launcher does not say (PMIx alone).
int launcherSize() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE"})
    if (envInt(name) >= 0) return envInt(name);
  return -1;
}
#endif

}  // namespace

MpiWorld::MpiWorld() {
  char name[256] = {};
  if (gethostname(name, sizeof name - 1) == 0) host_ = name;
  if (!underLauncher()) return;
#ifdef PHOTIC_WITH_MPI
  int provided = 0;
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_SERIALIZED, &provided);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
  std::atexit([] {
    int finalized = 0;
    MPI_Finalized(&finalized);
    if (!finalized) MPI_Finalize();
  });
  // Rank 0 talks to the other ranks from a thread of its own while its main thread renders.
  if (provided < MPI_THREAD_SERIALIZED) {
    MPI_Finalize();
    refuse(rank_, "the MPI library does not support MPI_THREAD_SERIALIZED, which photic sweep needs under mpirun");
  }
#else
  const int size = launcherSize();
  if (size != 1)
    refuse(launcherRank(), "this photic was built without MPI (PHOTIC_WITH_MPI), so under mpirun each of the " +
                               (size > 0 ? std::to_string(size) + " " : std::string()) +
                               "processes would run the whole sweep; run it without mpirun, or rebuild with MPI");
#endif
}

MpiWorld::~MpiWorld() = default;

#ifdef PHOTIC_WITH_MPI

void MpiWorld::send(int to, int tag, const std::string& text) const {
  MPI_Send(text.data(), int(text.size()), MPI_CHAR, to, tag, MPI_COMM_WORLD);
}

bool MpiWorld::tryReceive(int tag, int& from, std::string& text) const {
  int flag = 0;
  MPI_Status status;
  MPI_Iprobe(MPI_ANY_SOURCE, tag, MPI_COMM_WORLD, &flag, &status);
  if (!flag) return false;
  int count = 0;
  MPI_Get_count(&status, MPI_CHAR, &count);
  text.assign(size_t(count), '\0');
  from = status.MPI_SOURCE;
  MPI_Recv(text.data(), count, MPI_CHAR, from, tag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  return true;
}

std::string MpiWorld::receive(int from, int tag) const {
  auto pause = std::chrono::microseconds(20);
  for (;;) {
    int flag = 0;
    MPI_Status status;
    MPI_Iprobe(from, tag, MPI_COMM_WORLD, &flag, &status);
    if (flag) {
      int count = 0;
      MPI_Get_count(&status, MPI_CHAR, &count);
      std::string text(size_t(count), '\0');
      MPI_Recv(text.data(), count, MPI_CHAR, from, tag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      return text;
    }
    std::this_thread::sleep_for(pause);
    pause = std::min(pause * 2, std::chrono::microseconds(1000));
  }
}

#else

// A world of one process has no one to talk to: a call is a bug in the caller.
void MpiWorld::send(int, int, const std::string&) const { throw Error("MpiWorld::send in a world of one process"); }
bool MpiWorld::tryReceive(int, int&, std::string&) const { return false; }
std::string MpiWorld::receive(int, int) const { throw Error("MpiWorld::receive in a world of one process"); }

#endif

}  // namespace photic::cli
