#include "ipopt_cascade.hpp"

#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>

#include <chrono>
#include <cmath>

namespace safewalk::solver::testing {

namespace {

constexpr double kIpoptInf = 1e20;

double clip(double b) { return std::isfinite(b) ? b : (b > 0 ? kIpoptInf : -kIpoptInf); }

// One level's QP in (x, v): rows R (a, lb, ub) with their violation v, and
// hard rows H (a, lo, hi) of the earlier levels.
class LevelQp : public Ipopt::TNLP {
 public:
  LevelQp(const Eigen::MatrixXd& R, const Eigen::VectorXd& rlb, const Eigen::VectorXd& rub, const Eigen::MatrixXd& H,
          const Eigen::VectorXd& hlo, const Eigen::VectorXd& hhi, const Eigen::VectorXd& x0)
      : R_(R), rlb_(rlb), rub_(rub), H_(H), hlo_(hlo), hhi_(hhi), x0_(x0), n_(static_cast<int>(x0.size())),
        q_(static_cast<int>(R.rows())), h_(static_cast<int>(H.rows())) {}

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac, Ipopt::Index& nnz_h,
                    IndexStyleEnum& style) override {
    n = n_ + q_;
    m = q_ + h_;
    nnz_jac = q_ * (n_ + 1) + h_ * n_;
    nnz_h = q_;
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* xl, Ipopt::Number* xu, Ipopt::Index, Ipopt::Number* gl,
                       Ipopt::Number* gu) override {
    for (int i = 0; i < n; ++i) {
      xl[i] = -kIpoptInf;
      xu[i] = kIpoptInf;
    }
    for (int i = 0; i < q_; ++i) {
      gl[i] = clip(rlb_[i]);
      gu[i] = clip(rub_[i]);
    }
    for (int i = 0; i < h_; ++i) {
      gl[q_ + i] = clip(hlo_[i]);
      gu[q_ + i] = clip(hhi_[i]);
    }
    return true;
  }
  bool get_starting_point(Ipopt::Index, bool, Ipopt::Number* z, bool, Ipopt::Number*, Ipopt::Number*, Ipopt::Index,
                          bool, Ipopt::Number*) override {
    for (int j = 0; j < n_; ++j) z[j] = x0_[j];
    for (int i = 0; i < q_; ++i) {
      const double ax = n_ > 0 ? R_.row(i).dot(x0_) : 0.0;
      z[n_ + i] = ax > rub_[i] ? ax - rub_[i] : ax < rlb_[i] ? ax - rlb_[i] : 0.0;
    }
    return true;
  }
  bool eval_f(Ipopt::Index, const Ipopt::Number* z, bool, Ipopt::Number& f) override {
    f = 0.0;
    for (int i = 0; i < q_; ++i) f += z[n_ + i] * z[n_ + i];
    return true;
  }
  bool eval_grad_f(Ipopt::Index, const Ipopt::Number* z, bool, Ipopt::Number* g) override {
    for (int j = 0; j < n_; ++j) g[j] = 0.0;
    for (int i = 0; i < q_; ++i) g[n_ + i] = 2.0 * z[n_ + i];
    return true;
  }
  bool eval_g(Ipopt::Index, const Ipopt::Number* z, bool, Ipopt::Index, Ipopt::Number* g) override {
    Eigen::Map<const Eigen::VectorXd> xz(z, n_);
    for (int i = 0; i < q_; ++i) g[i] = (n_ > 0 ? R_.row(i).dot(xz) : 0.0) - z[n_ + i];
    for (int i = 0; i < h_; ++i) g[q_ + i] = n_ > 0 ? H_.row(i).dot(xz) : 0.0;
    return true;
  }
  bool eval_jac_g(Ipopt::Index, const Ipopt::Number*, bool, Ipopt::Index, Ipopt::Index, Ipopt::Index* iRow,
                  Ipopt::Index* jCol, Ipopt::Number* values) override {
    int k = 0;
    if (values == nullptr) {
      for (int i = 0; i < q_; ++i) {
        for (int j = 0; j < n_; ++j, ++k) {
          iRow[k] = i;
          jCol[k] = j;
        }
        iRow[k] = i;
        jCol[k] = n_ + i;
        ++k;
      }
      for (int i = 0; i < h_; ++i)
        for (int j = 0; j < n_; ++j, ++k) {
          iRow[k] = q_ + i;
          jCol[k] = j;
        }
    } else {
      for (int i = 0; i < q_; ++i) {
        for (int j = 0; j < n_; ++j) values[k++] = R_(i, j);
        values[k++] = -1.0;
      }
      for (int i = 0; i < h_; ++i)
        for (int j = 0; j < n_; ++j) values[k++] = H_(i, j);
    }
    return true;
  }
  bool eval_h(Ipopt::Index, const Ipopt::Number*, bool, Ipopt::Number obj_factor, Ipopt::Index, const Ipopt::Number*,
              bool, Ipopt::Index, Ipopt::Index* iRow, Ipopt::Index* jCol, Ipopt::Number* values) override {
    for (int i = 0; i < q_; ++i) {
      if (values == nullptr) {
        iRow[i] = jCol[i] = n_ + i;
      } else {
        values[i] = 2.0 * obj_factor;
      }
    }
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn status, Ipopt::Index, const Ipopt::Number* z, const Ipopt::Number*,
                         const Ipopt::Number*, Ipopt::Index, const Ipopt::Number*, const Ipopt::Number*,
                         Ipopt::Number obj, const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    status_ok = status == Ipopt::SUCCESS || status == Ipopt::STOP_AT_ACCEPTABLE_POINT;
    x = Eigen::Map<const Eigen::VectorXd>(z, n_);
    objective = obj;
  }

  bool status_ok = false;
  Eigen::VectorXd x;
  double objective = 0.0;

 private:
  const Eigen::MatrixXd& R_;
  const Eigen::VectorXd &rlb_, &rub_;
  const Eigen::MatrixXd& H_;
  const Eigen::VectorXd &hlo_, &hhi_;
  Eigen::VectorXd x0_;
  int n_, q_, h_;
};

}  // namespace

IpoptCascadeResult solve_with_ipopt(const Problem& problem, double tol, double fix_tol, const Eigen::VectorXd* anchor) {
  IpoptCascadeResult out;
  const int n = problem.num_variables;
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
  Eigen::MatrixXd H(0, n);
  Eigen::VectorXd hlo(0), hhi(0);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetIntegerValue("print_level", 0);
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetNumericValue("tol", tol);
  app->Options()->SetIntegerValue("max_iter", 3000);
  app->Options()->SetStringValue("hessian_constant", "yes");
  app->Options()->SetStringValue("jac_c_constant", "yes");
  app->Options()->SetStringValue("jac_d_constant", "yes");
  app->Options()->SetStringValue("mu_strategy", "adaptive");
  // Exact constraints: Ipopt relaxes bounds by 1e-8 (relative) by default and
  // accepts constraint violations up to 1e-4; the lower levels' optimal values
  // are sensitive to both (the fixed rows of 5.16 are equalities).
  app->Options()->SetNumericValue("bound_relax_factor", 0.0);
  app->Options()->SetNumericValue("constr_viol_tol", 1e-10);
  if (app->Initialize() != Ipopt::Solve_Succeeded) return out;
  out.ok = true;
  for (const Level& L : problem.levels) {
    // The level's non-free rows, simple bounds included.
    const int m = static_cast<int>(L.A.rows()), nb = static_cast<int>(L.x_lb.size());
    std::vector<int> keep;
    Eigen::MatrixXd All = Eigen::MatrixXd::Zero(m + nb, n);
    Eigen::VectorXd alb(m + nb), aub(m + nb);
    if (m > 0 && n > 0) All.topRows(m) = L.A;
    alb.head(m) = L.lb;
    aub.head(m) = L.ub;
    for (int j = 0; j < nb; ++j) {
      All(m + j, j) = 1.0;
      alb[m + j] = L.x_lb[j];
      aub[m + j] = L.x_ub[j];
    }
    for (int r = 0; r < m + nb; ++r)
      if (std::isfinite(alb[r]) || std::isfinite(aub[r])) keep.push_back(r);
    const int q = static_cast<int>(keep.size());
    Eigen::MatrixXd R(q, n);
    Eigen::VectorXd rlb(q), rub(q);
    for (int i = 0; i < q; ++i) {
      R.row(i) = All.row(keep[i]);
      rlb[i] = alb[keep[i]];
      rub[i] = aub[keep[i]];
    }
    double objective = 0.0;
    if (q > 0) {
      // The earlier levels' rows, with the dependent equalities left out:
      // they are implied (every fixed value comes from one point), and a
      // rank-deficient equality Jacobian makes Ipopt stall or stop early.
      std::vector<int> eq, keep_h;
      for (int i = 0; i < H.rows(); ++i) (hlo[i] == hhi[i] ? eq : keep_h).push_back(i);
      if (!eq.empty()) {
        Eigen::MatrixXd Et(n, eq.size());
        for (std::size_t j = 0; j < eq.size(); ++j) Et.col(j) = H.row(eq[j]).transpose() / std::max(1e-300, H.row(eq[j]).norm());
        Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(Et);
        qr.setThreshold(1e-10);
        qr.compute(Et);
        for (int j = 0; j < qr.rank(); ++j) keep_h.push_back(eq[qr.colsPermutation().indices()[j]]);
      }
      Eigen::MatrixXd Hf(keep_h.size(), n);
      Eigen::VectorXd hflo(keep_h.size()), hfhi(keep_h.size());
      for (std::size_t i = 0; i < keep_h.size(); ++i) {
        Hf.row(i) = H.row(keep_h[i]);
        hflo[i] = hlo[keep_h[i]];
        hfhi[i] = hhi[keep_h[i]];
      }
      Ipopt::SmartPtr<LevelQp> nlp = new LevelQp(R, rlb, rub, Hf, hflo, hfhi, x);
      const auto t0 = std::chrono::steady_clock::now();
      app->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(GetRawPtr(nlp)));
      out.time_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      out.ok = out.ok && nlp->status_ok;
      x = nlp->x;
      objective = nlp->objective;
    }
    out.objective.push_back(objective);
    // The minimizers of this level (5.16).
    const int h0 = static_cast<int>(H.rows());
    H.conservativeResize(h0 + q, n);
    hlo.conservativeResize(h0 + q);
    hhi.conservativeResize(h0 + q);
    const Eigen::VectorXd& xm = anchor != nullptr ? *anchor : x;
    for (int i = 0; i < q; ++i) {
      const double ax = n > 0 ? R.row(i).dot(xm) : 0.0;
      const double v = ax > rub[i] ? ax - rub[i] : ax < rlb[i] ? ax - rlb[i] : 0.0;
      double b = 0.0;
      if (std::isfinite(rlb[i])) b = std::abs(rlb[i]);
      if (std::isfinite(rub[i])) b = std::max(b, std::abs(rub[i]));
      H.row(h0 + i) = R.row(i);
      if (rlb[i] == rub[i] || std::abs(v) > fix_tol * (1.0 + R.row(i).norm() + b)) {
        hlo[h0 + i] = hhi[h0 + i] = ax;
      } else {
        hlo[h0 + i] = rlb[i];
        hhi[h0 + i] = rub[i];
      }
    }
  }
  out.x = x;
  return out;
}

}  // namespace safewalk::solver::testing
