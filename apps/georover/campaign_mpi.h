#pragma once
/// \file campaign_mpi.h
/// `georover campaign SPEC --mpi` under OpenMPI (`mpirun -np N …`): the ranks share one plan, each runs the
/// runs of its shard (todo[k] with k mod N = rank) as child processes, and every finished run travels to rank 0,
/// which alone owns the SQLite table, the CSV and the summary. This is the only file that includes <mpi.h>.
///
/// Messages (MPI_COMM_WORLD): rank 0 broadcasts a status word and then the runs its table already has (resume);
/// a rank sends one tagged text message per finished run (the run's record as JSON) and one "done" message
/// when its shard is over. Rank 0 polls for them between its own children, so it runs a shard too.
#include <optional>
#include <string>
#include <vector>

namespace georover_cli {

/// MPI_Init on construction (with thread level "single"), MPI_Finalize on destruction.
class CampaignMpi {
 public:
  CampaignMpi();
  ~CampaignMpi();
  CampaignMpi(const CampaignMpi&) = delete;
  CampaignMpi& operator=(const CampaignMpi&) = delete;

  int rank() const { return rank_; }
  int size() const { return size_; }

  /// Rank 0's `value` reaches every rank (collective: every rank calls it).
  void broadcast(int* value);
  void broadcast(std::vector<int>* values);

  /// To rank 0: one finished run (its record as JSON text), and, once, the end of this rank's shard.
  void send_record(const std::string& json_text);
  void send_done();

  /// On rank 0: the next record any rank sent, without waiting; nullopt when none is waiting. A "done" message
  /// is counted (done_ranks()) and not returned.
  std::optional<std::string> poll_record();
  int done_ranks() const { return done_ranks_; }

  /// Ends every rank at once (an I/O error on rank 0 after the runs started).
  [[noreturn]] void abort(int code);

 private:
  int rank_ = 0;
  int size_ = 1;
  int done_ranks_ = 0;
};

}  // namespace georover_cli
