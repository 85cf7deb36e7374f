"""Synthesis: choosing the free components -- the orchestration (:mod:`.core`), the two mechanisms'
API (:mod:`.serial`, :mod:`.parallel`), the seeded bulk sampler (:mod:`.sampler`, :mod:`.remainder`),
the choice among candidates and their objectives (:mod:`.choice`, :mod:`.objectives`), naming
(:mod:`.naming`), sliding springs off conflicts (:mod:`.sliding`) and the paper's explicit
construction (:mod:`.explicit`).  Imports design, behaviour, geometry and numerics."""
