// shim_util.cpp -- small helpers shared by the shim (exception -> status).
#include "dynsim.h"
