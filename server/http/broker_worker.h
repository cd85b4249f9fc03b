// `rotordem worker`: runs shards of broker jobs (broker.h) on any machine that reaches Redis and
// the API node over the network, with no shared file system.
//
// Loop: take a shard (XAUTOCLAIM a shard whose worker has not touched it for the visibility
// timeout, else XREADGROUP a new one), fetch the job document (rotordem:job:<id>), run the
// shard's speeds with core::run_sweep (the code path of a single-node run), POST the result
// (shard_codec.h, exact bytes) to the API node, then XACK and XDEL the entry. While a shard
// runs, a second thread XCLAIMs it every visibility/4 (JUSTID: the claim stays this worker's
// without counting a delivery) and polls rotordem:cancel:<job> every 0.5 s (the run's stop
// flag). A shard delivered more than --max-deliveries times (its workers died: kill -9, OOM,
// a lost node) is reported failed, with that reason, instead of run again. Every Redis or HTTP
// failure is retried with a backoff (a Redis restart, an API node restart): a result is never
// dropped before the API node has answered it.
#pragma once

namespace rotordem::server {

// argv[1] may be "worker" (skipped). 0 after --help, a SIGTERM/SIGINT or a passing --check;
// 1 for a failing --check or a refused token; 2 for bad options (each names the option).
int worker_main(int argc, char** argv);

}  // namespace rotordem::server
