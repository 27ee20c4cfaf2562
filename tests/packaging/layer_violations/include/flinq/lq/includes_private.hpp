// An installed header that includes a private header of src/.
#include "small_matrix_kernels.hpp"
