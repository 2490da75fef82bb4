// LD_PRELOAD shim for the user-mode-linux kernel (vcan-sandbox), x86-64 hosts only.
//
// Debian 12's UML kernel (6.1) saves and restores its processes' FPU state with
// PTRACE_GETREGSET / PTRACE_SETREGSET (NT_X86_XSTATE) and a buffer of its own, compiled-in size. The host
// kernel reads back any size but writes only a whole XSAVE area ("count != fpu_user_cfg.max_size"
// -> EFAULT). Where the host's area is larger than UML's (AMX: 11008 bytes), the first write fails and the
// guest's init dies at once ("ptrace set fp regs failed, errno = 14").
//
// The shim makes such a short write whole: it reads the tracee's full area, lays UML's bytes (the legacy
// area, the XSAVE header and the features UML knows) over its start and writes the full area back. The
// header's feature bits come from UML's buffer, so the features UML does not know stay in their initial
// state, as they would be on a host without them. Every other request passes through unchanged.
#define _GNU_SOURCE
#include <dlfcn.h>
#include <elf.h>
#include <stdarg.h>
#include <string.h>
#include <sys/ptrace.h>
#include <sys/types.h>
#include <sys/uio.h>

typedef long (*ptrace_fn)(int request, pid_t pid, void* addr, void* data);

static ptrace_fn real_ptrace(void) {
  static ptrace_fn fn;
  if (fn == NULL) {
    fn = (ptrace_fn)dlsym(RTLD_NEXT, "ptrace");
  }
  return fn;
}

long ptrace(enum __ptrace_request request, ...) {
  va_list args;
  va_start(args, request);
  const pid_t pid = va_arg(args, pid_t);
  void* const addr = va_arg(args, void*);
  void* const data = va_arg(args, void*);
  va_end(args);
  const ptrace_fn forward = real_ptrace();
  if (request != PTRACE_SETREGSET || (long)addr != NT_X86_XSTATE || data == NULL) {
    return forward((int)request, pid, addr, data);
  }
  // 64 KiB: more than any XSAVE layout so far (AMX: 11008 bytes). One buffer per host thread.
  static __thread unsigned char full[65536] __attribute__((aligned(64)));
  struct iovec whole = {full, sizeof full};
  const struct iovec* given = (const struct iovec*)data;
  if (forward(PTRACE_GETREGSET, pid, addr, &whole) == -1 || given->iov_len >= whole.iov_len) {
    return forward((int)request, pid, addr, data);
  }
  memcpy(full, given->iov_base, given->iov_len);
  return forward((int)request, pid, addr, &whole);
}
