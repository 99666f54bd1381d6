"""uvlm-fmu in the Python world: campaigns of ``uvlm-fmu`` runs on a Dask cluster.

``python -m uvlm_fmu.campaign FILE --out DIR [--scheduler ADDRESS | --local N]``; see
:mod:`uvlm_fmu.campaign` for the command, :mod:`uvlm_fmu.spec` for the campaign file,
:mod:`uvlm_fmu.bases` for the parameters of case files and ``.ssd`` systems, and
:mod:`uvlm_fmu.runner` for what one run leaves in its folder.
"""
