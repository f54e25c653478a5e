"""The labels of an LTS as a stormpy state labeling (`init` plus one label per proposition)."""
from __future__ import annotations

import numpy as np

from lts2smv.exporting.common import names_for
from lts2smv.lts import LTS


def storm_labeling(lts: LTS):
    """A stormpy StateLabeling of ``lts``'s states, under the PRISM names of its propositions."""
    from stormpy.datastructures import BitVector  # lazy: stormpy is optional
    from stormpy.models import StateLabeling

    n = lts.num_states
    labeling = StateLabeling(n)
    labeling.add_label("init")
    labeling.set_states("init", BitVector(n, [lts.initial]))
    for p, name in enumerate(names_for(lts, "prism").props):
        labeling.add_label(name)
        labeling.set_states(name, BitVector(n, np.flatnonzero(lts.labels[:, p]).tolist()))
    return labeling
