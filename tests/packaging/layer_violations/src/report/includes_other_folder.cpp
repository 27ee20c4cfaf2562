// A report file that includes a private header of the experiments folder.
#include "../experiments/sweep_io.hpp"
