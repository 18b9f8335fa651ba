#include "apps/georover/campaign_mpi.h"

#include <mpi.h>

#include <stdexcept>

namespace georover_cli {
namespace {

constexpr int kTagRecord = 1;
constexpr int kTagDone = 2;

void check(int rc, const char* what) {
  if (rc != MPI_SUCCESS) throw std::runtime_error(std::string("MPI: ") + what + " failed");
}

}  // namespace

CampaignMpi::CampaignMpi() {
  int initialised = 0;
  MPI_Initialized(&initialised);
  if (!initialised) check(MPI_Init(nullptr, nullptr), "MPI_Init");
  MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
  check(MPI_Comm_rank(MPI_COMM_WORLD, &rank_), "MPI_Comm_rank");
  check(MPI_Comm_size(MPI_COMM_WORLD, &size_), "MPI_Comm_size");
}

CampaignMpi::~CampaignMpi() {
  int finalised = 0;
  MPI_Finalized(&finalised);
  if (!finalised) MPI_Finalize();
}

void CampaignMpi::broadcast(int* value) { check(MPI_Bcast(value, 1, MPI_INT, 0, MPI_COMM_WORLD), "MPI_Bcast"); }

void CampaignMpi::broadcast(std::vector<int>* values) {
  int n = int(values->size());
  broadcast(&n);
  values->resize(size_t(n));
  if (n > 0) check(MPI_Bcast(values->data(), n, MPI_INT, 0, MPI_COMM_WORLD), "MPI_Bcast");
}

void CampaignMpi::send_record(const std::string& json_text) {
  check(MPI_Send(json_text.data(), int(json_text.size()), MPI_CHAR, 0, kTagRecord, MPI_COMM_WORLD), "MPI_Send");
}

void CampaignMpi::send_done() {
  char none = 0;
  check(MPI_Send(&none, 0, MPI_CHAR, 0, kTagDone, MPI_COMM_WORLD), "MPI_Send");
}

std::optional<std::string> CampaignMpi::poll_record() {
  while (true) {
    int flag = 0;
    MPI_Status st;
    check(MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st), "MPI_Iprobe");
    if (!flag) return std::nullopt;
    int n = 0;
    MPI_Get_count(&st, MPI_CHAR, &n);
    std::string text(size_t(n), '\0');
    check(MPI_Recv(text.data(), n, MPI_CHAR, st.MPI_SOURCE, st.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE), "MPI_Recv");
    if (st.MPI_TAG == kTagDone) {
      ++done_ranks_;
      continue;
    }
    return text;
  }
}

void CampaignMpi::abort(int code) {
  MPI_Abort(MPI_COMM_WORLD, code);
  std::abort();
}

}  // namespace georover_cli
