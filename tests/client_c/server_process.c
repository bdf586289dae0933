#define _POSIX_C_SOURCE 200809L

#include "server_process.h"

#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <stdio.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

extern char** environ;

/* Reads the first line the server prints, byte by byte (nothing past it is consumed). */
static int read_line(int fd, char* line, size_t capacity) {
  size_t used = 0;
  while (used + 1 < capacity) {
    char c;
    ssize_t n = read(fd, &c, 1);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    if (c == '\n') break;
    line[used++] = c;
  }
  line[used] = '\0';
  return used > 0 ? 0 : -1;
}

/* "... listening on 127.0.0.1:PORT, ..." -> "127.0.0.1:PORT". */
static int parse_address(const char* line, char* address, size_t capacity) {
  const char* at = strstr(line, "listening on ");
  size_t length = 0;
  if (at == NULL) return -1;
  at += strlen("listening on ");
  while (at[length] != '\0' && at[length] != ',' && at[length] != ' ') ++length;
  if (length == 0 || length >= capacity) return -1;
  memcpy(address, at, length);
  address[length] = '\0';
  return 0;
}

enum { kMaxArgs = 32 };

int server_process_start(const char* binary, const char* const* extra_args,
                         server_process* server) {
  static const char* const kFlags[] = {"--listen",  "127.0.0.1:0", "--metrics_port", "-1",
                                       "--threads", "2",           "--backend",      "cpu"};
  char* argv[kMaxArgs];
  size_t argc = 0, i;
  argv[argc++] = (char*)binary;
  for (i = 0; i < sizeof(kFlags) / sizeof(kFlags[0]); ++i) argv[argc++] = (char*)kFlags[i];
  for (i = 0; extra_args != NULL && extra_args[i] != NULL && argc + 1 < kMaxArgs; ++i) {
    argv[argc++] = (char*)extra_args[i];
  }
  argv[argc] = NULL;
  posix_spawn_file_actions_t actions;
  int pipe_fds[2];
  char line[512];
  memset(server, 0, sizeof(*server));
  if (pipe(pipe_fds) != 0) {
    perror("pipe");
    return -1;
  }
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, pipe_fds[1], STDOUT_FILENO);
  posix_spawn_file_actions_addclose(&actions, pipe_fds[0]);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, "/dev/null", O_WRONLY, 0);
  if (posix_spawn(&server->pid, binary, &actions, NULL, argv, environ) != 0) {
    fprintf(stderr, "cannot start %s\n", binary);
    posix_spawn_file_actions_destroy(&actions);
    close(pipe_fds[0]);
    close(pipe_fds[1]);
    return -1;
  }
  posix_spawn_file_actions_destroy(&actions);
  close(pipe_fds[1]);
  server->stdout_fd = pipe_fds[0];
  if (read_line(server->stdout_fd, line, sizeof(line)) != 0 ||
      parse_address(line, server->address, sizeof(server->address)) != 0) {
    fprintf(stderr, "smoke-server did not say where it listens: \"%s\"\n", line);
    server_process_stop(server);
    return -1;
  }
  return 0;
}

int server_process_stop(server_process* server) {
  int status = 0;
  if (server->pid <= 0) return -1;
  kill(server->pid, SIGTERM);
  while (waitpid(server->pid, &status, 0) < 0) {
    if (errno != EINTR) return -1;
  }
  server->pid = 0;
  close(server->stdout_fd);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}
