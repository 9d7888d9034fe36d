/* Formats the variadic FMI 2.0 log message (a printf format) and hands the text to
 * fmusyn_log_sink in Rust, which cannot define C-variadic functions on stable. */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

/* Longest message kept; longer ones are cut (an FMU may log megabytes). */
#define FMUSYN_MAX_MESSAGE 65536

void fmusyn_log_sink(void *env, const char *instance, int status, const char *category,
                     const char *message);

void fmusyn_logger(void *env, const char *instance, int status, const char *category,
                   const char *format, ...) {
    char small[1024];
    va_list args, again;
    if (format == NULL) {
        fmusyn_log_sink(env, instance, status, category, "");
        return;
    }
    va_start(args, format);
    va_copy(again, args);
    int n = vsnprintf(small, sizeof small, format, args);
    va_end(args);
    if (n < 0) {
        fmusyn_log_sink(env, instance, status, category, format);
    } else if ((size_t)n < sizeof small) {
        fmusyn_log_sink(env, instance, status, category, small);
    } else {
        size_t size = (n < FMUSYN_MAX_MESSAGE ? (size_t)n : FMUSYN_MAX_MESSAGE) + 1;
        char *big = malloc(size);
        if (big != NULL) {
            vsnprintf(big, size, format, again);
            fmusyn_log_sink(env, instance, status, category, big);
            free(big);
        } else {
            fmusyn_log_sink(env, instance, status, category, small);
        }
    }
    va_end(again);
}
