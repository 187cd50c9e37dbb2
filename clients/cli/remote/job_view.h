#pragma once
// How the CLI shows jobs: a status block, a list row, the live progress line, protobuf JSON.
#include <google/protobuf/message.h>

#include <string>

#include "metachron/v1/simulator.pb.h"

namespace metachron::cli {

std::string job_block(const v1::Job& job);  // `status`
std::string list_header();
std::string list_row(const v1::Job& job);                 // `list`
std::string progress_line(const v1::Job& job);            // `--watch`, redrawn in place
std::string to_json(const google::protobuf::Message& m);  // proto field names, one document

inline bool job_ended(const v1::Job& job) {
  return job.state() == v1::SUCCEEDED || job.state() == v1::FAILED || job.state() == v1::CANCELLED;
}

}  // namespace metachron::cli
