/**
 * @file drop_reporter.h
 * @brief The drop bookkeeping the nodelets share: a count and the last reason per diagnostics
 * key, reported as `drop_<key>` = "<n> dropped, last: <reason>" with a WARN summary.
 *
 * The throttled warning stays in the nodelet (NODELET_WARN_THROTTLE names the nodelet).
 * Not thread-safe: the caller holds the lock that guards its diagnostics.
 */
#pragma once

#include <diagnostic_updater/DiagnosticStatusWrapper.h>

#include <map>
#include <string>
#include <vector>

namespace dynamic_fusion_slam {

/// A rule of dropKeyOf(): a reason that contains `text` is filed under the diagnostics `key`.
struct DropRule {
  const char* text;
  const char* key;
};

/// The key of the first of @p rules whose text @p reason contains (so more specific rules go
/// first); "rejected" when none does. Maps a core's free-text rejection to a diagnostics key.
std::string dropKeyOf(const std::string& reason, const std::vector<DropRule>& rules);

class DropReporter {
 public:
  /// One more input dropped under @p key (e.g. "empty"), for the reason @p why.
  void add(const std::string& key, const std::string& why);
  /// How many were dropped under @p key (0 when none).
  long count(const std::string& key) const;
  /// Every key in key order as `drop_<key>`; the summary merged to WARN with @p summary
  /// (e.g. "sweeps dropped") when anything was dropped.
  void report(diagnostic_updater::DiagnosticStatusWrapper& stat, const std::string& summary) const;

 private:
  struct Entry {
    long count = 0;
    std::string last_reason;
  };
  std::map<std::string, Entry> entries_;
};

}  // namespace dynamic_fusion_slam
