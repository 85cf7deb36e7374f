"""Designs: the one frozen :class:`~compliance_synth.design.mechanism.Mechanism` and its components
(:mod:`.mechanism`, :mod:`.components`), the options it was made with (:mod:`.options`), its
construction record (:mod:`.record`), and what is measured of it -- quality (:mod:`.quality`),
physical conflicts (:mod:`.conflicts`), spring attachments (:mod:`.attachments`), rounding to a
grid (:mod:`.rounding`).  Imports behaviour, geometry and numerics."""
