"""Figure implementations, one module per topic; the public names are in
:mod:`flexcraft.plot`, and nothing outside this package imports matplotlib."""
