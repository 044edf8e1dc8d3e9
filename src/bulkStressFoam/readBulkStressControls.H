// Iteration controls: system/fvSolution, sub-dictionary bulkStress
const dictionary& stressControl = mesh.solutionDict().subDict("bulkStress");

{
    static const wordList known
    ({
        "loadSteps", "tolerance", "stepTolerance", "plasticTolerance",
        "minIterations", "stiffnessSweeps", "stiffnessTolerance",
        "maxDisplacement"
    });
    for (const word& key : stressControl.toc())
    {
        if (!known.found(key))
        {
            FatalIOErrorInFunction(stressControl)
                << "fvSolution bulkStress: unknown keyword " << key
                << ": expected one of " << flatOutput(known)
                << exit(FatalIOError);
        }
    }
}

const label nLoadSteps = stressControl.getOrDefault<label>("loadSteps", 1);
const scalar tolerance = stressControl.get<scalar>("tolerance");
const scalar stepTolerance =
    stressControl.getOrDefault<scalar>("stepTolerance", max(tolerance, 1e-2));
const scalar plasticTolerance =
    stressControl.getOrDefault<scalar>("plasticTolerance", 1e-4);
const label minIterations =
    stressControl.getOrDefault<label>("minIterations", 2);
const label stiffnessSweeps =
    stressControl.getOrDefault<label>("stiffnessSweeps", 1);
const scalar stiffnessTolerance =
    stressControl.getOrDefault<scalar>("stiffnessTolerance", 0.05);
const scalar maxDisplacement = stressControl.getOrDefault<scalar>
(
    "maxDisplacement",
    10*mag(mesh.bounds().span())
);

{
    auto bad = [&stressControl](const char* key, scalar v, const char* exp)
    {
        FatalIOErrorInFunction(stressControl)
            << "fvSolution bulkStress: keyword " << key << " = " << v
            << " is out of range: expected " << exp
            << exit(FatalIOError);
    };
    if (nLoadSteps < 1) bad("loadSteps", nLoadSteps, ">= 1");
    if (!(tolerance > 0 && tolerance < 1)) bad("tolerance", tolerance, "in (0, 1)");
    if (!(stepTolerance > 0 && stepTolerance < 1))
    {
        bad("stepTolerance", stepTolerance, "in (0, 1)");
    }
    if (!(plasticTolerance > 0)) bad("plasticTolerance", plasticTolerance, "> 0");
    if (minIterations < 1) bad("minIterations", minIterations, ">= 1");
    if (stiffnessSweeps < 1) bad("stiffnessSweeps", stiffnessSweeps, ">= 1");
    if (!(stiffnessTolerance > 0))
    {
        bad("stiffnessTolerance", stiffnessTolerance, "> 0");
    }
    if (!(maxDisplacement > 0)) bad("maxDisplacement", maxDisplacement, "> 0 m");
}

Info<< "Load steps " << nLoadSteps << ", tolerance " << tolerance
    << " (other steps " << stepTolerance << "), plastic tolerance "
    << plasticTolerance << ", stiffness sweeps " << stiffnessSweeps
    << " (tolerance " << stiffnessTolerance << ")" << nl << endl;
