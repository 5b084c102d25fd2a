"""Robot files: parakin TOML (:mod:`~parakin.io.toml`), CASPR models
(:mod:`~parakin.io.caspr`), WireX files (:mod:`~parakin.io.wirex`) and presets.

The readers are leaves that turn a file into constructor arguments; :mod:`parakin.io.load`
builds the robots (``pk.load_robot``). This ``__init__`` imports nothing, so the robot
classes can use the TOML writer without an import circle.
"""
