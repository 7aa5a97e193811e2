#pragma once
// The MPI job a `photic sweep` runs in, as plain C++: only cli/sweep_mpi.cpp sees mpi.h.
// Built without MPI (PHOTIC_WITH_MPI off, or MPI not found), or started without mpirun, the
// world is this one process and no MPI function is called.
#include <string>

namespace photic::cli {

class MpiWorld {
 public:
  // Joins the job when an MPI launcher started this process (mpirun, mpiexec, srun: the
  // variables OMPI_COMM_WORLD_SIZE, PMI_SIZE or PMIX_RANK are set). Without one, MPI is not
  // initialised: a singleton MPI_Init costs 0.45 s here and would slow every sweep. Under a
  // launcher in a build without MPI: InputError on rank 0 (the ranks would each run the
  // whole sweep), a silent exit 2 on the others.
  MpiWorld();
  // MPI_Finalize (which waits for every rank) runs when the process exits, after main has
  // printed rank 0's error: a rank that finalised and exited first, with the sweep's code,
  // would have mpirun kill rank 0 before it says why.
  ~MpiWorld();
  MpiWorld(const MpiWorld&) = delete;
  MpiWorld& operator=(const MpiWorld&) = delete;

  int rank() const { return rank_; }
  int size() const { return size_; }
  const std::string& host() const { return host_; }

  // Text messages between ranks (tag: what the message is). Waiting sleeps between polls:
  // OpenMPI's blocking calls spin on a core, which this rank's renderer needs.
  void send(int to, int tag, const std::string& text) const;
  // A message with this tag from any rank, if one has arrived; false otherwise.
  bool tryReceive(int tag, int& from, std::string& text) const;
  // Waits for the message with this tag from rank `from`.
  std::string receive(int from, int tag) const;

 private:
  int rank_ = 0, size_ = 1;
  std::string host_;
};

}  // namespace photic::cli
