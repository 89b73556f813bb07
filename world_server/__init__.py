"""The world process: physics (pymunk), sensing, landmarks, ground truth; ``node`` is the zenoh glue.

Pure modules: :mod:`~world_server.physics`, :mod:`~world_server.sensing`,
:mod:`~world_server.landmarks`, :mod:`~world_server.world` and :mod:`world_server.truth`.
Only the world knows true positions (DESIGN §2).
"""
