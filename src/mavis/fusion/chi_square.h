#pragma once

// Chi-square distribution for the innovation gates of the fusion filters, for the small degrees
// of freedom a per-axis or 3-vector measurement has (1 to 3). Closed-form CDFs, quantiles by
// bisection: exact to 1e-10, no tables.

namespace mavis::fusion {

// P(X <= x) for X ~ chi-square(dof), dof in {1, 2, 3}; 0 for x <= 0.
double ChiSquareCdf(int dof, double x);

// The x with ChiSquareCdf(dof, x) = probability, probability in (0, 1): e.g. (1, 0.95) -> 3.841,
// (3, 0.999) -> 16.27. Throws InvalidOptions for a dof or probability out of range.
double ChiSquareQuantile(int dof, double probability);

}  // namespace mavis::fusion
