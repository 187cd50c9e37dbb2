#pragma once
// Core <-> API messages (metachron.v1.Frame, JobSummary), shared by the daemon, the CLI's
// `results` and the tests so that all of them convert the same way.
//
// The core speaks mm / ms / mN, the API SI. To SI is one multiplication by 1e-3 per value, the
// very expression ResultWriter uses when it writes the CSV files; back to core units picks, for
// each value, a double that maps to exactly the same SI double again (exact_core_from_si). So
// core -> API -> core -> ResultWriter writes byte for byte the files `metachron run` writes.
#include <cstdint>
#include <string>

#include "core/observe/frame.h"
#include "core/observe/summary.h"
#include "metachron/v1/simulator.pb.h"

namespace metachron::wire {

void to_proto(const Frame& f, v1::Frame* out);
v1::Frame to_proto(const Frame& f);
Frame from_proto(const v1::Frame& f);

// Also sets summary_json = summary_json(s), the file `run` writes: `results` writes it verbatim.
void to_proto(const Summary& s, v1::JobSummary* out);

// A double x with x * 1e-3 == si exactly (the inverse of the mm -> m conversion, where one
// exists within a few ulps; si * 1e3 otherwise).
double exact_core_from_si(double si);

// "jobs/{id}" <-> id. Ids are [a-z0-9-]{1,64}; parse_job_name accepts the bare id too and
// returns "" for anything else (a malformed name).
std::string job_name(const std::string& id);
std::string parse_job_name(const std::string& name);

}  // namespace metachron::wire
