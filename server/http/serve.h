// `rotordem serve`: the HTTP/JSON service. See `rotordem serve --help` and
// README.md ("The service").
#pragma once

namespace rotordem::server {

// argv as main() has it: argv[1] may be "serve" (skipped). Returns the process exit status:
// 0 after --help or a graceful drain (SIGTERM/SIGINT), 2 for bad flags or config (each error
// names the option), 1 when the server cannot start (data directory, store, address).
int serve_main(int argc, char** argv);

// `rotordem healthcheck [--listen HOST:PORT] [--path /livez] [--timeout 3]`: exit 0 when the
// server answers 200 (the container's HEALTHCHECK; no curl in the runtime image). argv[1] may be
// "healthcheck" (skipped).
int healthcheck_main(int argc, char** argv);

// `rotordem worker`: server/http/broker_worker.h.
int worker_main(int argc, char** argv);

}  // namespace rotordem::server
