// rotordem_schema_gen DIR: writes DIR/scene.schema.json, DIR/job.schema.json,
// DIR/run_config.schema.json and DIR/study_job.schema.json from the parser's field tables (run
// it on api/schema/ after changing a table; the api tests fail until the files match).
#include <cstdio>
#include <fstream>
#include <iostream>
#include <string>

#include "api/schema.h"
#include "api/study_job.h"

namespace {

bool write(const std::string& path, const nlohmann::json& schema) {
  std::ofstream out(path);
  out << schema.dump(2) << '\n';
  return static_cast<bool>(out);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: rotordem_schema_gen DIR\n";
    return 2;
  }
  const std::string dir = argv[1];
  bool ok = write(dir + "/scene.schema.json", rotordem::api::scene_schema());
  ok = write(dir + "/job.schema.json", rotordem::api::job_schema()) && ok;
  ok = write(dir + "/run_config.schema.json", rotordem::api::run_config_schema()) && ok;
  ok = write(dir + "/study_job.schema.json", rotordem::api::study_job_schema()) && ok;
  if (!ok) std::cerr << "rotordem_schema_gen: cannot write to " << dir << '\n';
  return ok ? 0 : 1;
}
