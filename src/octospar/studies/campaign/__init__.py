"""Monte Carlo campaigns: a YAML spec of axes over the config and the flight, run on Dask, results in SQLite.

``spec`` validates the file, ``runs`` expands it into keyed runs, ``runner`` flies them (each run
stores its own result, so a killed campaign resumes), ``stats`` gives success rates with Wilson
intervals, reach percentiles, survival against depth and failure modes.
"""

from octospar.studies.campaign.runner import ALWAYS_KEPT, RESULTS, CampaignRun, execute_run, run_campaign
from octospar.studies.campaign.runs import Run, expand
from octospar.studies.campaign.spec import CampaignSpec, load_spec, parse_spec
from octospar.studies.campaign.stats import outcomes, summarize, wilson

__all__ = [
    "ALWAYS_KEPT",
    "RESULTS",
    "CampaignRun",
    "CampaignSpec",
    "Run",
    "execute_run",
    "expand",
    "load_spec",
    "outcomes",
    "parse_spec",
    "run_campaign",
    "summarize",
    "wilson",
]
