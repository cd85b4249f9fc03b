#include "api/schema.h"

#include "api/detail/job_fields.h"
#include "api/detail/scene_fields.h"

namespace rotordem::api {

nlohmann::json scene_schema() { return detail::document_schema<core::Scene>("rotordem scene"); }

nlohmann::json job_schema() { return detail::document_schema<detail::JobInput>("rotordem job"); }

nlohmann::json run_config_schema() {
  return detail::document_schema<core::RunConfig>("rotordem run configuration");
}

}  // namespace rotordem::api
