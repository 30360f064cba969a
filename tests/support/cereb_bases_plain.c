/* The plain C bases loop under another name on the host, for the tuned-loop check (tuned_check.c). */
#define dp_cereb_bases_step dp_cereb_bases_step_plain
#include "../../src/cereb/cereb_bases.c"
