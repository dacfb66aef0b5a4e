// The MPI mode of `pipeflow run|resume --mpi` (docs/cluster.md "MPI"): rank 0 owns the
// results database and hands runs out; ranks 1..N-1 run engines (each a TBB pool of --threads)
// and send checkpoints and results back; rank 0 writes them through the same RunLedger as the
// local scheduler (sweep/run_ledger.hpp). Built with MPI only when CMake finds it (PIPEFLOW_HAVE_MPI); otherwise
// run_campaign_mpi refuses with an InputError (exit 2) before anything is written.
#pragma once
#include <functional>
#include <memory>
#include <string>

#include "sweep/scheduler.hpp"

namespace pipeflow {

struct MpiOutcome {
  bool coordinator = false;  ///< true on rank 0 (which has the report); workers: false
  SchedulerReport report;
  std::string db_path;
};

/// True when this binary was built with MPI.
bool mpi_built();

/// Runs this process as one rank of an MPI job (MPI_Init_thread .. MPI_Finalize inside). Rank 0
/// calls `prepare` (validate the input, take the run lock, register the campaign) and then
/// coordinates until every worker has finished; if `prepare` throws, the workers are sent home
/// and the exception is rethrown on rank 0. Worker ranks use opt.threads and opt.checkpoint_every.
MpiOutcome run_campaign_mpi(const std::function<SessionTarget()>& prepare, const SchedulerOptions& opt);

}  // namespace pipeflow
