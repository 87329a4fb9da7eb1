// Temporary: generators are implemented in mesh/generators.cpp (issue 7); delete when it lands.
#include "mesh/generators.h"
