// run_campaign_mpi in a build without MPI (PIPEFLOW_HAVE_MPI off): --mpi is refused, exit 2.
#include "engine/scene_error.hpp"
#include "sweep/mpi_campaign.hpp"

namespace pipeflow {

bool mpi_built() { return false; }

MpiOutcome run_campaign_mpi(const std::function<SessionTarget()>&, const SchedulerOptions&) {
  throw InputError({{"--mpi", "", "this pipeflow was built without MPI; install libopenmpi-dev and rebuild "
                                  "(cmake finds it automatically; see docs/cluster.md)"}});
}

}  // namespace pipeflow
