// The public header alone, compiled as C++17 with -Wall -Wextra -Werror -pedantic.
#include "AMD_AO.h"

int main() { return 0; }
