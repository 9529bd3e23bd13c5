/// @file
/// Solving one Dubins edge: validation, normalization, multi-start and the conversion of
/// the best start back to physical units. The backends call this per edge.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "gto/colloc/dubins_edge_parts.h"
#include "gto/colloc/dubins_solver.h"
#include "gto/colloc/edge.h"
#include "gto/span.h"

namespace gto {

/// Empty if the query can be solved with cars; otherwise why not (for kBadInput).
std::string checkEdgeQuery(const EdgeQuery& q, Span<const DubinsCar> cars);

/// The interval scales of opt's mesh (scale_j = N f_j / sum f; they sum to N), as the
/// NLP takes them; empty for the uniform mesh.
template <typename T>
std::vector<T> edgeMeshScales(const SolveOptions& opt);

extern template std::vector<double> edgeMeshScales<double>(const SolveOptions&);
extern template std::vector<float> edgeMeshScales<float>(const SolveOptions&);

/// The knots' time fractions of opt's mesh (n + 1 of them, 0 to 1), as the starts sample
/// their guesses at.
template <typename T>
std::vector<T> edgeKnotFractions(const SolveOptions& opt);

extern template std::vector<double> edgeKnotFractions<double>(const SolveOptions&);
extern template std::vector<float> edgeKnotFractions<float>(const SolveOptions&);

/// Number of starts solve functions try for q: 1 with a user guess, else K (+1 with the
/// Dubins warm start).
int edgeStartCount(const EdgeQuery& q, const SolveOptions& opt);

/// Builds start s (0 .. edgeStartCount - 1) of a checked query: the normalized NLP and its
/// primal initial point (knots and h), exactly as the solve functions do.
template <typename T>
void buildEdgeStart(const EdgeQuery& q, const DubinsCar& car, const SolveOptions& opt, int s, DubinsNlp<T>* nlp,
                    DubinsPoint<T>* x);

extern template void buildEdgeStart<double>(const EdgeQuery&, const DubinsCar&, const SolveOptions&, int,
                                            DubinsNlp<double>*, DubinsPoint<double>*);
extern template void buildEdgeStart<float>(const EdgeQuery&, const DubinsCar&, const SolveOptions&, int,
                                           DubinsNlp<float>*, DubinsPoint<float>*);

/// Start s of a checked query in parts, for a caller that samples the warm start elsewhere
/// (the CUDA backend, on the device): the head, and the n + 1 knots into w, unless start s
/// is the analytic warm start; that one leaves w alone, puts its path into *warm and returns
/// true (its knots are dubinsWarmStartKnot's). frac: edgeKnotFractions(opt). buildEdgeStart
/// is this plus the sampling.
template <typename T>
bool buildEdgeStartParts(const EdgeQuery& q, const DubinsCar& car, const SolveOptions& opt, int s, const T* frac,
                         EdgeStartHead<T>* head, DubinsWarmPath<T>* warm, Vector<T, 4>* w);

extern template bool buildEdgeStartParts<double>(const EdgeQuery&, const DubinsCar&, const SolveOptions&, int,
                                                 const double*, EdgeStartHead<double>*, DubinsWarmPath<double>*,
                                                 Vector<double, 4>*);
extern template bool buildEdgeStartParts<float>(const EdgeQuery&, const DubinsCar&, const SolveOptions&, int,
                                                const float*, EdgeStartHead<float>*, DubinsWarmPath<float>*,
                                                Vector<float, 4>*);

/// Whether start s of a query is the analytic warm start (buildEdgeStartParts returns true).
bool edgeStartIsWarm(const EdgeQuery& q, const SolveOptions& opt, int s);

/// A solver of one start (another NLP solver, e.g. Ipopt): solves nlp from the primal
/// point in x and leaves its final point there.
using StartSolver = std::function<DubinsSolveReport(const DubinsNlp<double>&, DubinsPoint<double>&)>;

/// solveDubinsEdge with another start solver (double precision): same starts, same
/// selection of the best, same results format.
EdgeResult solveDubinsEdgeWith(const EdgeQuery& q, Span<const DubinsCar> cars, const SolveOptions& opt,
                               const StartSolver& solveStart);

/// A solver of start s (0 .. edgeStartCount - 1) of one edge in precision T that looks up
/// where another device solved it: nlp carries only the mesh (n, cost, scale), and the
/// final point goes into x (only its knots and h are read). A report whose defects are set
/// (not negative) gives the final knots' defects, which are then not recomputed.
template <typename T>
using IndexedStartSolver = std::function<DubinsSolveReport(int s, const DubinsNlp<T>&, DubinsPoint<T>&)>;

/// solveDubinsEdge with starts solved elsewhere (the CUDA backend's results): same
/// checks, same selection of the best start, same results format.
template <typename T>
EdgeResult solveDubinsEdgeFrom(const EdgeQuery& q, Span<const DubinsCar> cars, const SolveOptions& opt,
                               const IndexedStartSolver<T>& solveStart);

extern template EdgeResult solveDubinsEdgeFrom<double>(const EdgeQuery&, Span<const DubinsCar>, const SolveOptions&,
                                                       const IndexedStartSolver<double>&);
extern template EdgeResult solveDubinsEdgeFrom<float>(const EdgeQuery&, Span<const DubinsCar>, const SolveOptions&,
                                                      const IndexedStartSolver<float>&);

/// Solves one edge on the calling thread with solver's workspace (options as validated).
template <typename T>
EdgeResult solveDubinsEdge(const EdgeQuery& q, Span<const DubinsCar> cars, const SolveOptions& opt,
                           DubinsIpSolver<T>& solver);

extern template EdgeResult solveDubinsEdge<double>(const EdgeQuery&, Span<const DubinsCar>,
                                                   const SolveOptions&, DubinsIpSolver<double>&);
extern template EdgeResult solveDubinsEdge<float>(const EdgeQuery&, Span<const DubinsCar>,
                                                  const SolveOptions&, DubinsIpSolver<float>&);

}  // namespace gto
