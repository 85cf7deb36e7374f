"""The service layer: what a command or an API call does with files, over the engine.

Layers, bottom to top: the engine (``compliance_synth.*`` but this package) → ``schemas`` (I/O:
models, YAML, schema export, atomic writes) → the service → ``cli``.  This is the only package of
``compliance_synth`` that imports ``schemas``; nothing here is imported with the package, so
importing the engine stays free of I/O, YAML and matplotlib.

- :mod:`.api`: ``synthesize_serial`` / ``synthesize_parallel`` taking a spec's plain data;
- :mod:`.synthesize`: a spec file to its mechanism documents and diagrams (``csynth serial``,
  ``parallel``, ``batch``);
- :mod:`.documents`: a Mechanism's file text, diagram and report;
- :mod:`.verify`: ``csynth verify`` (and ``compliance_synth.verify``);
- :mod:`.refit`: ``csynth verify --refit``;
- :mod:`.outputs`: ``write_mechanism``, ``draw`` and the diagram in SVG, PNG or PDF.
"""
