/* Programmer-misuse checks of the core, routed through one hook the application provides. */
#ifndef DACPAINT_ASSERT_H
#define DACPAINT_ASSERT_H

/*
 * DP_ASSERT(c) calls dp_assert_failed() when c is false. The host library
 * provides one that prints and aborts (src/util/assert.c); a firmware image
 * provides its own (e.g. a breakpoint and reset). Define DP_ASSERT before
 * including any dacpaint header to replace the macro itself.
 */
#ifndef DP_ASSERT
#ifdef __cplusplus
extern "C"
#endif
    void
    dp_assert_failed(const char *file, int line, const char *expr);
#define DP_ASSERT(c) ((c) ? (void)0 : dp_assert_failed(__FILE__, __LINE__, #c))
#endif

#endif
