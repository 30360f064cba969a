/* The plain C skin module pass under another name on the host, for the tuned-pass check (tuned_check_skin.c). */
#define dp_skin_modules dp_skin_modules_plain
#include "../../src/skin/skin_modules.c"
