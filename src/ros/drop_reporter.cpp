#include "dynamic_fusion_slam/ros/drop_reporter.h"

namespace dynamic_fusion_slam {

std::string dropKeyOf(const std::string& reason, const std::vector<DropRule>& rules) {
  for (const DropRule& r : rules) {
    if (reason.find(r.text) != std::string::npos) return r.key;
  }
  return "rejected";
}

void DropReporter::add(const std::string& key, const std::string& why) {
  Entry& e = entries_[key];
  ++e.count;
  e.last_reason = why;
}

long DropReporter::count(const std::string& key) const {
  const auto it = entries_.find(key);
  return it == entries_.end() ? 0 : it->second.count;
}

void DropReporter::report(diagnostic_updater::DiagnosticStatusWrapper& stat, const std::string& summary) const {
  for (const auto& kv : entries_) {
    if (kv.second.count <= 0) continue;
    stat.mergeSummary(diagnostic_msgs::DiagnosticStatus::WARN, summary);
    stat.add("drop_" + kv.first, std::to_string(kv.second.count) + " dropped, last: " + kv.second.last_reason);
  }
}

}  // namespace dynamic_fusion_slam
