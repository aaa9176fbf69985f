#pragma once
// The chi-square distribution with 4 degrees of freedom, for the Mahalanobis gates of 4-D box
// measurements (the EKFs') and the gate caps an associator under load asks for (hypothesiser.h):
//   P(chi2_4 <= q) = 1 - exp(-q/2) (1 + q/2),
// with 2 degrees of freedom in closed form, P(chi2_2 <= q) = 1 - exp(-q/2).
namespace skytrack::tracker {

double Chi2Dof4Cdf(double q);
// The q with Chi2Dof4Cdf(q) = p, by bisection to double precision; p in (0, 1) (else
// std::invalid_argument).
double Chi2Dof4Quantile(double p);
// -2 ln(1 - p); p in (0, 1) (else std::invalid_argument).
double Chi2Dof2Quantile(double p);

}  // namespace skytrack::tracker
