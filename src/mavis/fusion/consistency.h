#pragma once

// Consistency figures of a Kalman filter: NEES (normalised estimation error squared, needs the
// truth) and NIS (normalised innovation squared, from the filter alone), and the chi-square
// bounds they are judged against. chi_square.h covers 1 to 3 degrees of freedom in closed form;
// here any dof (a 6-dof pose gate, the sum of N Monte-Carlo NEES values) through the
// regularised incomplete gamma function.

#include <Eigen/Core>

namespace mavis::fusion {

// P(X <= x) for X ~ chi-square(dof), dof >= 1; 0 for x <= 0.
double ChiSquareCdfAnyDof(int dof, double x);
// The x with ChiSquareCdfAnyDof(dof, x) = probability; throws InvalidOptions for dof < 1 or a
// probability outside (0, 1).
double ChiSquareQuantileAnyDof(int dof, double probability);

// e^T P^-1 e for an error e and its covariance P (symmetric positive definite; MAVIS_CHECK).
double NormalisedErrorSquared(const Eigen::VectorXd& error, const Eigen::MatrixXd& covariance);

// Two-sided bounds of the average of num_runs independent chi-square(dof) values (ANEES/ANIS
// over Monte-Carlo runs, Bar-Shalom): [q((1-p)/2), q((1+p)/2)] of chi-square(num_runs dof),
// divided by num_runs. p = 0.95 gives the usual 95 % interval.
struct ChiSquareInterval {
  double lower = 0.0;
  double upper = 0.0;
};
ChiSquareInterval AverageChiSquareBounds(int dof, int num_runs, double probability = 0.95);

}  // namespace mavis::fusion
