"""Post-processing of results files: plots (``flexsat plot``), movies (``flexsat animate``) and
VTK export (``flexsat export``)."""
