/**
 * @file report.h
 * @brief Text table and JSON rendering of an EvaluationReport (units in the labels/keys:
 * metres, degrees, percent, frames). Undefined figures print as "n/a" (table) / null (JSON).
 */
#pragma once

#include "dynamic_fusion_slam/core/eval/evaluator.h"

#include <string>

namespace dynamic_fusion_slam {
namespace core {
namespace eval {

/// Human-readable table, one figure a line ("label  value unit").
std::string formatReportTable(const EvaluationReport& report);

/// JSON object with every figure of the report (keys snake_case with unit suffixes).
std::string reportToJson(const EvaluationReport& report);

}  // namespace eval
}  // namespace core
}  // namespace dynamic_fusion_slam
