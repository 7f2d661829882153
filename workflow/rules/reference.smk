# Validation targets of the method's section 5: the cantilever (Fig. S2A) and the reference
# swimmer with its reconstruction (Figs. S2B-E, S3).


rule cantilever:
    output:
        nc="results/validation/cantilever.nc",
        json="results/validation/cantilever.json",
        png=report("results/validation/cantilever.png", caption="../report/cantilever.rst", category="Validation"),
        pdf="results/validation/cantilever.pdf",
    params:
        cfg=config["validation"]["cantilever"],
        lib=lib_hash("forward.py", "beam.py", "reference/beams.py", "validation.py", "plots.py"),
    conda:
        "../envs/fishbeam.yaml"
    log:
        "logs/validation/cantilever.log",
    script:
        "../scripts/cantilever.py"


rule reference_swimmer:
    output:
        ref="results/validation/reference_swimmer.nc",
        rec="results/validation/reconstruction.nc",
        json="results/validation/reconstruction.json",
        s2=report("results/validation/reference_swimmer.png", caption="../report/swimmer.rst", category="Validation"),
        s2pdf="results/validation/reference_swimmer.pdf",
        png=report("results/validation/reconstruction.png", caption="../report/reconstruction.rst", category="Validation"),
        pdf="results/validation/reconstruction.pdf",
    params:
        cfg=config["validation"]["swimmer"],
        head_fraction=config["frames"]["head_fraction"],
        spline={k: config["inverse"][k] for k in ("n_control", "spline_degree")},
        lib=lib_hash("forward.py", "beam.py", "reference/swimmer.py", "morphology.py", "frames.py", "derivatives.py",
                     "inverse.py", "splines.py", "validation.py", "plots.py"),
    conda:
        "../envs/fishbeam.yaml"
    log:
        "logs/validation/reference_swimmer.log",
    script:
        "../scripts/reference_swimmer.py"


rule offset_study:
    output:
        json="results/validation/offset.json",
        png=report("results/validation/offset.png", caption="../report/offset.rst", category="Validation"),
        pdf="results/validation/offset.pdf",
    params:
        chosen=config["fluid"]["offset"],
        surface={k: v for k, v in surface_params().items() if k != "offset"},
        lib=lib_hash("validation.py", "reference/stokeslet_body.py", "reference/dumps.py", "reference/flows.py",
                     "fluidforces.py", "amr.py", "ibamr.py", "surface.py", "traction.py", "plots.py"),
    conda:
        "../envs/fishbeam.yaml"
    log:
        "logs/validation/offset.log",
    script:
        "../scripts/offset_study.py"


rule larva_comparison:
    input:
        cfd="results/larva/internal_forces.nc",
        truth="results/larva-truth/internal_forces.nc",
    output:
        json="results/validation/larva_comparison.json",
        png=report("results/validation/larva_comparison.png", caption="../report/larva_comparison.rst", category="Validation"),
        pdf="results/validation/larva_comparison.pdf",
    params:
        lib=lib_hash("plots.py", "validation.py", "signals.py"),
    conda:
        "../envs/fishbeam.yaml"
    log:
        "logs/validation/larva_comparison.log",
    script:
        "../scripts/larva_comparison.py"


rule reduced_comparison:
    input:
        cfd="results/larva/internal_forces.nc",
        rft="results/larva-rft/internal_forces.nc",
        ebt="results/larva-ebt/internal_forces.nc",
    output:
        json="results/validation/reduced_comparison.json",
        png=report("results/validation/reduced_comparison.png", caption="../report/reduced_comparison.rst", category="Validation"),
        pdf="results/validation/reduced_comparison.pdf",
    params:
        lib=lib_hash("plots.py", "validation.py", "signals.py"),
    conda:
        "../envs/fishbeam.yaml"
    log:
        "logs/validation/reduced_comparison.log",
    script:
        "../scripts/reduced_comparison.py"
