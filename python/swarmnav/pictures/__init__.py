"""Pictures of a run: static figures (``plot``), a look inside the controller (``insight``),
animations (``animate``), the HTML replay (``replay``) and the HTML report (``report``).

Each module takes a :class:`swarmnav.Result` (from ``swarmnav.run`` or ``swarmnav.load_run``)
and draws or writes one kind of picture; ``swarmnav plot|animate|replay|report`` call them.
"""
