"""Can a real INS weigh the Earth? The realisable models, the aids, the design studies, the peer.

Parts (private): ``_configs`` (aid configurations, :func:`run_config`, :func:`aid_table`),
``_truth`` (realisability and the nonlinear-truth runs), ``_design`` (design sweeps, pairs,
plain answers), ``_peer`` (the inu comparison).
"""
from gravalign.realins._configs import (
    CONFIGS,
    MODELS,
    TRUTH_CASES,
    AidConfig,
    AidTable,
    TableRow,
    aid_table,
    run_config,
)
from gravalign.realins._design import (
    G_NAMES,
    DesignSweep,
    PairStudy,
    PlainAnswers,
    design_grid,
    design_sweep,
    dwell_sweep,
    g_sigma_hv,
    pair_study,
    plain_answers,
)
from gravalign.realins._peer import PEER_CASES, T_NED_ENU, PeerComparison, inu_comparison, matched_experiment
from gravalign.realins._truth import Realisability, aided_truth, realisability

__all__ = ['AidConfig', 'AidTable', 'CONFIGS', 'DesignSweep', 'G_NAMES', 'MODELS', 'PEER_CASES', 'PairStudy', 'PeerComparison', 'PlainAnswers', 'Realisability', 'TRUTH_CASES', 'T_NED_ENU', 'TableRow', 'aid_table', 'aided_truth', 'design_grid', 'design_sweep', 'dwell_sweep', 'g_sigma_hv', 'inu_comparison', 'matched_experiment', 'pair_study', 'plain_answers', 'realisability', 'run_config']
