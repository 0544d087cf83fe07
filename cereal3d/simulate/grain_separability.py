"""How separable the simulated rice grains are by their true traits: the simulator's own statement.

The paper told its rice varieties apart 47 % of the time, indica from japonica 99.8 % and filled
from unfilled about 90 %. The demo's varieties should be about as hard; this module measures it,
so that the classification stage's accuracy can be compared with what the simulated truth allows.
The measure is the cross-validated accuracy of a Gaussian Bayes classifier (quadratic discriminant
analysis, the Bayes rule when classes are Gaussian) on the logarithms of the true l, w, h, V and S
of a large draw of grains. They are measured on coarse meshes of the true shapes, without the
projections, which would take ~0.2 s a grain; those five carry the size and fullness differences.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from sklearn.discriminant_analysis import QuadraticDiscriminantAnalysis
from sklearn.model_selection import StratifiedKFold, cross_val_score

from cereal3d.grains.traits import principal_frame, solid_traits
from cereal3d.simulate.grain_shapes import UnfilledSpec, VarietySpec, draw_grain, grain_mesh

#: Classification tasks on rice grains: their labels.
TASKS = ("variety", "subspecies", "filled")

_COARSE_SECTIONS = (36, 30)


def stated_separability(
    varieties: Mapping[str, VarietySpec], unfilled: UnfilledSpec, n_per_variety: int, seed: int
) -> dict[str, float]:
    """Cross-validated (5-fold, stratified) accuracy per task on `n_per_variety` grains of each rice
    variety, filled or not as each variety's unfilled_fraction draws."""
    rng = np.random.default_rng(seed)
    features, labels = [], {task: [] for task in TASKS}
    for name, variety in varieties.items():
        if variety.species != "rice":
            continue
        for _ in range(n_per_variety):
            filled = bool(rng.random() >= variety.unfilled_fraction)
            vertices, triangles = grain_mesh(
                draw_grain(variety, filled, unfilled, rng), _COARSE_SECTIONS
            )
            local = principal_frame(vertices, triangles).to_frame(vertices)
            features.append(np.log(solid_traits(local, triangles)))
            labels["variety"].append(name)
            labels["subspecies"].append(variety.subspecies)
            labels["filled"].append(filled)
    x = np.array(features)
    folds = StratifiedKFold(5, shuffle=True, random_state=seed)
    return {
        task: float(
            cross_val_score(
                QuadraticDiscriminantAnalysis(reg_param=1e-3), x, np.array(y), cv=folds
            ).mean()
        )
        for task, y in labels.items()
    }
