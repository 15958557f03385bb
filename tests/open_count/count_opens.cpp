// SPDX-License-Identifier: Apache-2.0
// LD_PRELOAD shim for tests: appends a line to $IRNUC_COUNT_OPENS_OUT each time the process opens
// the file $IRNUC_COUNT_OPENS (compared by real path), so a test counts the opens of one file.
#undef _FORTIFY_SOURCE
#include <dlfcn.h>
#include <fcntl.h>
#include <limits.h>
#include <unistd.h>

#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <cstring>

extern "C" {

typedef int (*open_fn)(const char*, int, ...);
typedef int (*openat_fn)(int, const char*, int, ...);
typedef FILE* (*fopen_fn)(const char*, const char*);

static open_fn real_open(void) {
  static open_fn f;
  if (!f) f = (open_fn)dlsym(RTLD_NEXT, "open");
  return f;
}

// Records one open of `path` when it is the watched file (same real path).
static void note(const char* path) {
  const char* target = getenv("IRNUC_COUNT_OPENS");
  const char* out = getenv("IRNUC_COUNT_OPENS_OUT");
  if (!path || !target || !out) return;
  const char* base = std::strrchr(target, '/');
  if (!strstr(path, base ? base + 1 : target)) return;  // cheap filter before realpath
  char a[PATH_MAX], b[PATH_MAX];
  if (!realpath(path, a) || !realpath(target, b) || strcmp(a, b) != 0) return;
  const int fd = real_open()(out, O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) return;
  const ssize_t n = write(fd, "open\n", 5);
  (void)n;
  close(fd);
}

static mode_t mode_arg(int flags, va_list ap) {
  return (flags & (O_CREAT | O_TMPFILE)) ? (mode_t)va_arg(ap, int) : 0;
}

#define DEFINE_OPEN(name)                         \
  int name(const char* path, int flags, ...) {    \
    static open_fn f;                             \
    if (!f) f = (open_fn)dlsym(RTLD_NEXT, #name); \
    va_list ap;                                   \
    va_start(ap, flags);                          \
    const mode_t m = mode_arg(flags, ap);         \
    va_end(ap);                                   \
    note(path);                                   \
    return f(path, flags, m);                     \
  }
#define DEFINE_OPENAT(name)                             \
  int name(int dir, const char* path, int flags, ...) { \
    static openat_fn f;                                 \
    if (!f) f = (openat_fn)dlsym(RTLD_NEXT, #name);     \
    va_list ap;                                         \
    va_start(ap, flags);                                \
    const mode_t m = mode_arg(flags, ap);               \
    va_end(ap);                                         \
    note(path);                                         \
    return f(dir, path, flags, m);                      \
  }
#define DEFINE_FOPEN(name)                         \
  FILE* name(const char* path, const char* mode) { \
    static fopen_fn f;                             \
    if (!f) f = (fopen_fn)dlsym(RTLD_NEXT, #name); \
    note(path);                                    \
    return f(path, mode);                          \
  }

DEFINE_OPEN(open)
DEFINE_OPEN(open64)
DEFINE_OPENAT(openat)
DEFINE_OPENAT(openat64)
DEFINE_FOPEN(fopen)
DEFINE_FOPEN(fopen64)

// The fortified entry points _FORTIFY_SOURCE builds call instead of open/openat.
int __open_2(const char* path, int flags);
int __open64_2(const char* path, int flags);
int __openat_2(int dir, const char* path, int flags);
int __openat64_2(int dir, const char* path, int flags);
int __open_2(const char* path, int flags) { return open(path, flags); }
int __open64_2(const char* path, int flags) { return open64(path, flags); }
int __openat_2(int dir, const char* path, int flags) { return openat(dir, path, flags); }
int __openat64_2(int dir, const char* path, int flags) { return openat64(dir, path, flags); }

}  // extern "C"
