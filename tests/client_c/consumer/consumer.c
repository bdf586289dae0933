/* Built against an installed libsmoke_client (install_test.sh): the header compiles as C99,
 * the library loads, its version is the header's, and a call reports its error. */
#include <smoke_client.h>
#include <stdio.h>
#include <string.h>

int main(void) {
  char header[32];
  smoke_connect_options options;
  smoke_connection* connection = NULL;
  int code;
  snprintf(header, sizeof(header), "%d.%d.%d", SMOKE_CLIENT_VERSION_MAJOR,
           SMOKE_CLIENT_VERSION_MINOR, SMOKE_CLIENT_VERSION_PATCH);
  if (strcmp(header, smoke_client_version()) != 0) {
    fprintf(stderr, "header %s, library %s\n", header, smoke_client_version());
    return 1;
  }
  smoke_connect_options_init(&options); /* no address */
  code = smoke_connect(&options, &connection);
  if (code != SMOKE_INVALID_ARGUMENT || strstr(smoke_last_error_message(), "address") == NULL) {
    fprintf(stderr, "smoke_connect: %s: %s\n", smoke_status_name(code), smoke_last_error_message());
    return 1;
  }
  printf("consumer: smoke_client %s, errors work\n", smoke_client_version());
  return 0;
}
