"""Landmark-based exploration (dissertation ch. 5): all pure, except :mod:`.store` (JSON files).

* :mod:`.frontier` — frontier identification over ordered landmark pairs (§5.2.1, Fig 5.3);
* :mod:`.cost_utility` — navigation weights eq. 5.1, cost, utility eq. 5.2, CU eq. 5.3, greedy
  assignment;
* :mod:`.mission` — mission ``exploration`` (Algorithm 7), :class:`.mission.ExplorationMission`;
* :mod:`.baseline` — mission ``exploration-random`` (random-walk baseline, Fig 5.13);
* :mod:`.exploitation` — mission ``exploitation`` (navigation on a saved complex, Fig 5.12);
* :mod:`.metrics` — truth metrics ρ, κ, Acc (§5.3) for the world's judge;
* :mod:`.store` — saving / loading a landmark complex with its bearing lookup table.

The landmark complex itself (Algorithm 8) is ``coordinator.topology.landmark_complex``.
"""
