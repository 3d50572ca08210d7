# Helpers shared by the rules: config validation, the epd commands of this environment, campaigns.
import os
import sys

from snakemake.exceptions import WorkflowError
from snakemake.utils import validate

import epd
from epd.campaign import load_campaign
from epd.campaign.refine import refine_campaign
from epd.errors import InputError, UserError
from epd.lammps_runtime import venv_lib_dir



def _merged_config(cli):
    """Repository defaults <- working-directory config/config.yaml <- --configfile/--config (``cli``)."""
    import yaml
    from snakemake.utils import update_config

    base_file = os.path.join(workflow.basedir, "config", "config.yaml")
    with open(base_file) as fh:
        merged = yaml.safe_load(fh)
    local = os.path.abspath(os.path.join("config", "config.yaml"))
    if os.path.isfile(local) and local != os.path.abspath(base_file):
        with open(local) as fh:
            update_config(merged, yaml.safe_load(fh) or {})
    update_config(merged, cli)
    return merged


_merged = _merged_config(config)
config.clear()
config.update(_merged)
validate(config, schema="../schemas/config.schema.yaml")

BIN = os.path.dirname(sys.executable)
EPD = os.path.join(BIN, "epd")
CAMPAIGN_PY = f"{sys.executable} -m epd.campaign"
EPD_VERSION = epd.__version__
# Multi-task runs outside Slurm: the venv's mpirun (Hydra) with the venv's libmpi on the library
# path; the slurm profile replaces this `mpi` resource by srun (the executor plugin's MPI way).
LOCAL_MPI = f"env LD_LIBRARY_PATH={venv_lib_dir()} {venv_lib_dir().parent / 'bin' / 'mpirun'}"

wildcard_constraints:
    campaign="[A-Za-z0-9_-]{1,40}",
    point="p[0-9a-f]{12}",
    seed="[0-9]+",
    run="seed[0-9]+_np[0-9]+",


def scene_arg(scene):
    """A shipped scene name, or the path of a scene file listed in config['scene_files']."""
    return config.get("scene_files", {}).get(scene, scene)


def scene_inputs(wc):
    """The scene file of a single scene and the files it reads (a zeta CSV) as inputs: a change of either reruns
    it; shipped scenes: their YAML."""
    path = config.get("scene_files", {}).get(wc.scene)
    if path is None:
        shipped = os.path.join(os.path.dirname(epd.__file__), "scenes", f"{wc.scene}.yaml")
        return [shipped] if os.path.exists(shipped) else []
    return [path, *_files_read_by(path)]


def _files_read_by(scene_path):
    """The files a scene file names (epd.content.input_files), relative ones beside it; none if it is unreadable
    (the run's job refuses it, naming the key)."""
    import yaml

    from epd.content import input_files

    try:
        with open(scene_path) as fh:
            raw = yaml.safe_load(fh)
    except (OSError, yaml.YAMLError):
        return []
    base = os.path.dirname(os.path.abspath(scene_path))
    files = input_files(raw) if isinstance(raw, dict) else {}
    return [p if os.path.isabs(p) else os.path.join(base, p) for p in map(str, files.values())]


def _job(stage, campaign=None):
    res = {"runtime_min": 60, "mem_mb": 2000, **config.get("resources", {}).get(stage, {})}
    if campaign is not None:
        res.update(CAMPAIGNS[campaign].spec.get("resources", {}).get(stage, {}))
    return res


def runtime_min(stage):
    """Wall-time limit (min) of a job of ``stage`` from the config; a campaign's own resources win."""
    return lambda wc: int(_job(stage, getattr(wc, "campaign", None))["runtime_min"])


def mem_mb(stage):
    return lambda wc: int(_job(stage, getattr(wc, "campaign", None))["mem_mb"])


def slurm_resources():
    """slurm_partition / slurm_account from the config, only when set (null: the cluster's default)."""
    slurm = config.get("slurm", {})
    out = {}
    if slurm.get("partition"):
        out["slurm_partition"] = slurm["partition"]
    if slurm.get("account"):
        out["slurm_account"] = slurm["account"]
    return out


def _load_campaigns():
    out = {}
    for name, spec in config.get("campaigns", {}).items():
        try:
            out[name] = load_campaign(name, spec, workdir=os.getcwd(), also=(workflow.basedir,))
            if "refine" in spec:  # the points decided runs add (repeat the invocation for the next level)
                out[name] = refine_campaign(out[name], root=os.getcwd()).campaign
        except (InputError, UserError) as exc:
            raise WorkflowError(f"config: {exc}") from None
    return out


CAMPAIGNS = _load_campaigns()


def campaign_runs(campaign):
    """The finished-run folders of a campaign (one per point and seed)."""
    c = CAMPAIGNS[campaign]
    return [f"results/campaigns/{campaign}/runs/{r.point.id}/{r.key}" for r in c.runs]


def campaign_analyses(campaign):
    c = CAMPAIGNS[campaign]
    return [f"results/campaigns/{campaign}/analysis/{r.point.id}/{r.key}/analysis.json" for r in c.runs]


def campaign_steps(wc):
    steps = CAMPAIGNS[wc.campaign].spec.get("steps")
    return f"--steps {int(steps)}" if steps else ""


