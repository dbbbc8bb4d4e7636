"""Post-processing of results files: plots (``flexsat plot``)."""
