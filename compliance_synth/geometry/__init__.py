"""Geometry: points and lines as homogeneous 3-vectors -- twists and wrenches, joins and meets
(:mod:`.screws`, Eqs. 1–7, 13, 22), exact segment predicates (:mod:`.segments`), the regions of
Props. 3/4 (ii) (:mod:`.regions`), workspaces and the circle construction in a disk
(:mod:`.workspace`, :mod:`.circle`), and the paper's construction in scale-free form
(:mod:`.construction`, Eqs. 58/59, 64–66).  Imports only numerics."""
