#pragma once
// Base of observers that write one CSV time series (one row per observation).
#include <string>
#include <vector>

#include "sphlab/interfaces.hpp"
#include "sphlab/output.hpp"
#include "sphlab/simulation.hpp"

namespace sphlab {

class SeriesObserver : public Observer {
 public:
  SeriesObserver(const Params& params, const SceneContext& context, std::string file, std::vector<std::string> columns)
      : interval_(observer_interval(params, context)), file_(std::move(file)), columns_(std::move(columns)) {}
  double interval() const override { return interval_; }
  void start(const Simulation& simulation) override {
    series_ = CsvSeries(simulation.context().output_dir / file_, columns_);
  }
  json save_state() const override { return series_.content(); }
  void restore_state(const json& state) override { series_.restore(state.get<std::string>()); }

 protected:
  void append(const std::vector<double>& row) { series_.append(row); }

 private:
  double interval_;
  std::string file_;
  std::vector<std::string> columns_;
  CsvSeries series_;
};

}  // namespace sphlab
