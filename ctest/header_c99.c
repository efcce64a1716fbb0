/* The public header alone, compiled as C99 with -Wall -Wextra -Werror -pedantic. */
#include "AMD_AO.h"

int main(void) { return 0; }
