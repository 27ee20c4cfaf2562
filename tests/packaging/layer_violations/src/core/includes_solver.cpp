// A core file that includes the solver, a layer above core.
#include "flinq/solver/ilq_solver.hpp"
