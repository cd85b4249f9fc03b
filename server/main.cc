// rotordem: the command-line entry point (simulate, sweep, validate, modes, serve).
#include <cstring>
#include <iostream>
#include <string>

#include "server/cli_commands.h"
#include "stiff/cvode_solver.h"
#ifdef ROTORDEM_WITH_SERVER
#include "server/http/serve.h"
namespace rotordem::server {
int token_hash_main(int argc, char** argv);  // server/http/auth.cc
}  // namespace rotordem::server
#endif

namespace rotordem::cli {
int modes_main(int argc, char** argv);     // server/cli_modes.cc
int continue_main(int argc, char** argv);  // server/cli_continue.cc
}  // namespace rotordem::cli

namespace {

constexpr const char* kUsage = R"(rotordem - nonlinear rotor dynamics with a discrete element model

Usage: rotordem <command> [options]

Commands:
  simulate SCENE.json   run one scene at one speed; orbits, contact forces, Poincare samples
  sweep JOB.json        run a job over a speed range and classify the motion at each speed
  validate FILE.json    check a scene or a job document and print every error
  modes SCENE.json      natural frequencies and mode shapes (lateral, torsion), span reduction
  continue SCENE.json   trace a periodic orbit in speed (stable and unstable), its Floquet
                        multipliers and bifurcations (fold, period doubling, Neimark-Sacker)
  serve                 start the HTTP service (job queue, worker pool, JSON and HDF5 results)
  worker                run the shards of `serve --broker` jobs (Redis Streams) on this machine
  healthcheck           GET /livez of a running server; exit 0 on 200 (container HEALTHCHECK)
  token-hash            the SHA-256 of an API token for serve's tokens file (--generate: a new one)

Run `rotordem <command> --help` for the options of a command.
Exit codes: 0 ok, 1 invalid input, 2 usage error, 3 run diverged, 4 output not written.
)";

}  // namespace

int main(int argc, char** argv) {
  rotordem::stiff::register_cvode();  // integrator bdf (and automatic on stiff scenes)
  if (argc < 2 || std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0) {
    std::cout << kUsage;
    return argc < 2 ? rotordem::cli::kExitUsage : rotordem::cli::kExitOk;
  }
  const std::string command = argv[1];
  if (command == "simulate") return rotordem::cli::simulate_main(argc, argv);
  if (command == "sweep") return rotordem::cli::sweep_main(argc, argv);
  if (command == "validate") return rotordem::cli::validate_main(argc, argv);
  if (command == "modes") return rotordem::cli::modes_main(argc, argv);
  if (command == "continue") return rotordem::cli::continue_main(argc, argv);
#ifdef ROTORDEM_WITH_SERVER
  if (command == "serve") return rotordem::server::serve_main(argc, argv);
  if (command == "healthcheck") return rotordem::server::healthcheck_main(argc, argv);
  if (command == "worker") return rotordem::server::worker_main(argc, argv);
  if (command == "token-hash") return rotordem::server::token_hash_main(argc, argv);
#endif
  std::cerr << "rotordem: unknown command \"" << command << "\"\n\n" << kUsage;
  return rotordem::cli::kExitUsage;
}
