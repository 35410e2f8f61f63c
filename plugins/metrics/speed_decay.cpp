// Decay of the maximum speed against an exponential reference exp(-rate t) (Taylor-Green vortex).
#include <meniscus/registry.hpp>

#include <cmath>

namespace meniscus {
namespace {

template <int D>
class SpeedDecay : public Metric<D> {
 public:
  explicit SpeedDecay(const Params& p) : rate_(p.num("rate")), t_min_(p.num("t_min")) {}
  static PluginInfo info() {
    return {PluginKind::Metric, "speed_decay",
            "Fits log(max|v|) = a - k t by least squares over the samples with t >= t_min and compares k with the expected "
            "rate. Values: decay_rate, decay_rate_exact, decay_rate_rel_err, and speed_ratio_err, the largest "
            "|max|v|(t) / max|v|(0) / exp(-rate t) - 1| seen so far.",
            "Taylor & Green 1937: max|v| ~ exp(-8 pi^2 nu t / L^2)",
            {P("rate", ParamType::Number, "expected decay rate k of the maximum speed").unit("1/s").min(0, true),
             P("t_min", ParamType::Number, "ignore samples before this time (initial acoustic transient)").unit("s").min(0).def(0.0)}};
  }
  std::vector<std::string> names() const override {
    return {"decay_rate", "decay_rate_exact", "decay_rate_rel_err", "speed_ratio_err"};
  }
  void sample(const MetricContext<D>& c) override {
    const Vec<D>* v = c.vector("v");
    double vmax = 0;
    for (Index i = 0; i < c.n(); ++i) vmax = std::max(vmax, v[i].norm());
    if (n_ == 0) v0_ = vmax;
    if (v0_ > 0) ratio_err_ = std::max(ratio_err_, std::abs(vmax / v0_ / std::exp(-rate_ * c.t) - 1));
    ++n_;
    if (c.t < t_min_ || !(vmax > 0)) return;
    const double y = std::log(vmax);
    st_ += c.t; sy_ += y; stt_ += c.t * c.t; sty_ += c.t * y; ++m_;
  }
  std::vector<double> values() const override {
    double k = NAN;
    if (m_ >= 2) {
      const double den = m_ * stt_ - st_ * st_;
      if (den > 0) k = -(m_ * sty_ - st_ * sy_) / den;
    }
    return {k, rate_, std::abs(k - rate_) / rate_, ratio_err_};
  }

 private:
  double rate_, t_min_;
  double v0_ = 0, ratio_err_ = 0;
  double st_ = 0, sy_ = 0, stt_ = 0, sty_ = 0;
  long n_ = 0, m_ = 0;
};
MENISCUS_REGISTER_METRIC(SpeedDecay);

}  // namespace
}  // namespace meniscus
