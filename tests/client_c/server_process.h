/* A smoke-server process for the C API tests: started on a free loopback port (--listen
 * 127.0.0.1:0, the cpu backend, no metrics endpoint, plus the caller's flags such as --insecure),
 * its address read from the line it prints first, stopped with SIGTERM. POSIX only. Not
 * thread-safe; one call at a time. */
#ifndef SMOKE_TESTS_CLIENT_C_SERVER_PROCESS_H_
#define SMOKE_TESTS_CLIENT_C_SERVER_PROCESS_H_

#include <sys/types.h>

typedef struct server_process {
  pid_t pid;
  int stdout_fd;    /* kept open so that the server never writes into a closed pipe */
  char address[64]; /* "127.0.0.1:PORT" */
} server_process;

/* Starts `binary` with `extra_args` (NULL, or a NULL-terminated list of further flags); 0 on
 * success, -1 (with a message on stderr) when it did not start or did not say where it listens. */
int server_process_start(const char* binary, const char* const* extra_args, server_process* server);
/* SIGTERM, then waits for it; returns its exit status (0 for a clean shutdown), -1 on error. */
int server_process_stop(server_process* server);

#endif /* SMOKE_TESTS_CLIENT_C_SERVER_PROCESS_H_ */
