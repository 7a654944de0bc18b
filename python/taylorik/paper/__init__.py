"""The paper's experiments, apart from the library.

Its set-ups, the convergence studies, the Eq. 3 runs and ``taylorik reproduce``.

``import taylorik`` does not import this package; import what you need, e.g.
``from taylorik.paper import experiments, studies``:

- :mod:`taylorik.paper.experiments`: the paper's set-ups and numbers (docs/experiments.md);
- :mod:`taylorik.paper.studies`: convergence studies, the maximum error's slope against σ;
- :mod:`taylorik.paper.eq3`: the null-space objectives (Eq. 3) shown on closed paths;
- :mod:`taylorik.paper.reproduce`: ``taylorik reproduce``, every run and the report.
"""
