"""Pal, Awasthi & Geubelle, Granular Matter 15 (2013): the paper's constants, Table 1, its
normalisations and wave laws, and the reproduction of its Sect. 3 (``granwave reproduce``)."""
