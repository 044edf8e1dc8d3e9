/*---------------------------------------------------------------------------*\
  =========                 |
  \\      /  F ield         | foam-bulk: bulk solids in OpenFOAM
   \\    /   O peration     |
    \\  /    A nd           | Built against OpenFOAM v1912 (openfoam.com)
     \\/     M anipulation  |
-------------------------------------------------------------------------------
License
    GNU General Public License v3 or later, as OpenFOAM. Derived from
    OpenFOAM's solidDisplacementFoam (Copyright (C) 2011-2016 OpenFOAM
    Foundation).

Application
    bulkStressFoam

Description
    Static (filling-state) stresses of a bulk solid at rest in a silo:
    segregated finite-volume solver of small-strain, quasi-static
    equilibrium under gravity for the displacement D [m], with a
    compaction-law (hypoelastic) stiffness, a Drucker-Prager cone and
    Coulomb friction walls. Equation numbers are the foam-bulk seed
    paper's; EN 1991-4 for the wall.

    Equilibrium (quasi-static, small strain), sigma the Cauchy stress [Pa]
    with tension positive:
    \f[ \nabla\cdot\sigma + \rho_b g = 0 \f]
    solved as solidDisplacementFoam does (compact normal stress): the
    implicit part laplacian(impK, D) with impK = 2 mu + lambda, the rest
    div(sigma - impK grad D) explicit from the last iterate.

    Constitutive law (bulkElastoPlasticLaw): Hooke's law in increments,
    \f[ \Delta\sigma = 2\mu\,\Delta\varepsilon
                     + \lambda_L\,tr(\Delta\varepsilon)\,I \f]
    with Poisson's ratio nu = lambda/(1 + lambda) from the lambda-meter
    (eq 9: K_o = nu/(1 - nu) = lambda) and Young's modulus from the
    compaction law (eq 10) at the current stress,
    E = 3 rho_b max(p, pMin)(1 - lambda)/((1 + lambda) rho_s Gamma); then
    the return to the cone q0 = d + p tan(phi_beta) (eq 3) with
    d = d0 + md p_e (eq 6) and p_e of the compacted bed (eqs 5, 10),
    radial at fixed p, to the apex in tension. The plastic strain enters
    equilibrium as an explicit correction (the returned stress in the
    explicit divergence), as solids4foam-style segregated solvers do.

    Loading and stiffness: gravity in loadSteps equal increments; within a
    load step the stiffness is frozen (a linear increment), and the step is
    solved again from its start ("sweep") with the E at the stress reached
    while E changes by more than stiffnessTolerance (volume-weighted
    relative change), up to stiffnessSweeps times. The first step's first
    sweep has a uniform E, at p = rho_b |g| h/2 (h the bed's height, the
    mesh's extent along g: the unloaded bed has no eq 10 stiffness), and
    the first step gets one sweep more. With the defaults (one load step,
    stiffnessSweeps 1) E is eq 10's at the stress of the uniform-E solution.
    Since E is proportional to p, a sweep from zero is well posed only with
    E frozen: an E updated with the stress in the same iteration makes
    sigma = C(E(sigma)):eps homogeneous in sigma and the iteration diverges.
    A later load step's first sweep has the E at the stress of its start
    (forward in load); D is then best under-relaxed (relaxationFactors
    fields D, 0.7), else the explicit plastic correction can oscillate.

    Convergence: an iteration is one "Time". A sweep has converged when
    the equilibrium residual (the out-of-balance force of the D equation at
    the current D, sum over the cells of its largest in-plane component,
    over the weight of the bed at the current load) is below stepTolerance
    and the plastic strain changes by less than max(plasticTolerance,
    stepTolerance) (relative to the largest strain) over an iteration, at
    least minIterations times; the last sweep of the last step goes on to
    tolerance and plasticTolerance. OpenFOAM's own residual lines
    ("Solving for Dx, Initial residual = ...") are printed as usual but are
    not judged: each component is normalised by itself, so a component that
    is zero (Dx of a confined column, Dy of a wedge) shows round-off.

    Boundary conditions for D: bulkCoulombWallDisplacement (a wall with
    Coulomb friction and adhesion; mu 0: frictionless),
    bulkTractionDisplacement (traction-free surface by default), fixedValue
    (a closed gate), wedge, empty, symmetryPlane.

    Fields written (at write times and at the end): D [m]; sigma [Pa],
    tension positive; p = -tr(sigma)/3 [Pa] and sigmaEq = sqrt(3 J2) [Pa]
    (compressive positive); yielded (1 where the stress is on the cone);
    epsP, the plastic strain; E [Pa]; on a Coulomb wall, D's patch entries
    sigmaN (wall normal stress, compressive positive) and traction (of the
    wall on the material) [Pa].

    Exit status: 0 converged; 1 FATAL ERROR (bad input, or diverged: D
    not finite or larger than maxDisplacement); 2 not converged at endTime
    (the last iteration is written).

Usage
    bulkStressFoam [-case DIR]

    constant/bulkStressProperties: see bulkElastoPlasticLaw.H (rhoB,
    lambda, stiffness, rhoS, Gamma, pMin, E, plasticity, tanPhiBeta, d0,
    md, rhoBLambda, rhoB0, p0). constant/g: gravity [m/s2].

    system/fvSolution, sub-dictionary bulkStress:
    \table
        Property         | Description                      | Required | Default
        loadSteps        | gravity increments               | no       | 1
        stiffnessSweeps  | solves of a step with updated E  | no       | 1
        stiffnessTolerance | E change that asks for a sweep | no       | 0.05
        tolerance        | equilibrium residual, last sweep | yes      |
        stepTolerance    | the same, the other sweeps       | no       | max(tolerance, 1e-2)
        plasticTolerance | relative plastic-strain change   | no       | 1e-4
        minIterations    | iterations per sweep at least    | no       | 2
        maxDisplacement  | diverged beyond [m]              | no       | 10 x mesh span
    \endtable

    Example:
    \verbatim
    bulkStress
    {
        loadSteps        1;
        stiffnessSweeps  1;
        tolerance        1e-5;
        stepTolerance    1e-2;
        plasticTolerance 1e-5;
    }
    relaxationFactors { fields { D 1; } }
    \endverbatim

    and a solver for D (symmetric: PCG or GAMG), schemes grad(D),
    div(sigma) and laplacian(DD,D) in system/fvSchemes; controlDict endTime
    is the largest number of iterations.

    Runs in parallel (decomposePar, mpirun -np N bulkStressFoam -parallel,
    reconstructPar): the wall and surface conditions write their value, so
    the utilities read them as generic patch fields.

SourceFiles
    bulkStressFoam.C
    createFields.H
    readBulkStressControls.H

\*---------------------------------------------------------------------------*/

#include "fvCFD.H"
#include "bulkElastoPlasticLaw.H"
#include "bulkCoulombWallDisplacementFvPatchVectorField.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{

//- The out-of-balance force of the D equation at the current D, its
//  largest in-plane component summed over the cells, over the weight
scalar forceResidual(const fvVectorMatrix& DEqn, const scalar weight)
{
    // A x - b per cell (fvMatrix::residual() counts processor interfaces
    // twice; operator& counts them once)
    const fvMesh& mesh = DEqn.psi().mesh();
    const vectorField r((DEqn & DEqn.psi())().primitiveField()*mesh.V());
    scalar res = 0;
    for (direction cmpt = 0; cmpt < vector::nComponents; ++cmpt)
    {
        if (mesh.geometricD()[cmpt] == 1)
        {
            res = max(res, gSum(mag(r.component(cmpt))));
        }
    }
    return res/max(weight, VSMALL);
}


//- The change of E from the current one to the one at the stress sigma,
//  relative, volume-weighted: sum |E_new - E| V/sum E_new V
scalar stiffnessChange
(
    const bulkElastoPlasticLaw& law,
    const volScalarField& E,
    const volSymmTensorField& sigma
)
{
    const scalarField& V = E.mesh().V();
    const scalarField Enew(law.E(-tr(sigma.primitiveField())/3));
    return gSum(mag(Enew - E.primitiveField())*V)/max(gSum(Enew*V), VSMALL);
}


//- Hooke's law on the strain increment of the step (E frozen), returned to
//  the cone, and the plastic strain, in one pass over cells or faces;
//  returns the yielded count, raises dEpsP to the largest change of the
//  plastic strain and epsMax to the largest strain
label updateStress
(
    const bulkElastoPlasticLaw& law,
    const scalar nu,
    const tensorField& gradD,
    const tensorField& gradD0,
    const symmTensorField& sigma0,
    const symmTensorField& epsP0,
    const scalarField& E,
    symmTensorField& sigma,
    symmTensorField& epsP,
    scalarField* yielded,
    scalar& dEpsP,
    scalar& epsMax
)
{
    label n = 0;
    forAll(sigma, i)
    {
        const scalar twoMu = E[i]/(1 + nu);
        const scalar lambdaL = nu*E[i]/((1 + nu)*(1 - 2*nu));
        const symmTensor dEps(symm(gradD[i] - gradD0[i]));
        const symmTensor trial
        (
            sigma0[i] + twoMu*dEps + (lambdaL*tr(dEps))*symmTensor::I
        );

        symmTensor s(trial);
        const bool y = law.plastic() && law.returnToCone(s);

        // The returned part of the trial stress over C
        symmTensor eP(epsP0[i]);
        if (y)
        {
            const symmTensor dS(trial - s);
            eP += dev(dS)/twoMu + (tr(dS)*(1 - 2*nu)/(3*E[i]))*symmTensor::I;
        }

        dEpsP = max(dEpsP, mag(eP - epsP[i]));
        epsMax = max(epsMax, mag(symm(gradD[i])));
        sigma[i] = s;
        epsP[i] = eP;
        if (yielded)
        {
            (*yielded)[i] = y ? 1 : 0;
        }
        n += y ? 1 : 0;
    }
    return n;
}


//- A new load step: friction acts on the slip from here
void startStep(volVectorField& D)
{
    volVectorField::Boundary& Db = D.boundaryFieldRef();
    forAll(Db, patchi)
    {
        if (isA<bulkCoulombWallDisplacementFvPatchVectorField>(Db[patchi]))
        {
            refCast<bulkCoulombWallDisplacementFvPatchVectorField>
            (
                Db[patchi]
            ).startStep();
        }
    }
}


//- Faces that stick on the Coulomb walls
label nStick(const volVectorField& D)
{
    label n = 0;
    forAll(D.boundaryField(), patchi)
    {
        const fvPatchVectorField& pf = D.boundaryField()[patchi];
        if (isA<bulkCoulombWallDisplacementFvPatchVectorField>(pf))
        {
            n += refCast<const bulkCoulombWallDisplacementFvPatchVectorField>
            (
                pf
            ).nStick();
        }
    }
    return n;
}

} // End namespace Foam


int main(int argc, char *argv[])
{
    argList::addNote
    (
        "Static stresses of a bulk solid at rest (the filled silo):"
        " small-strain equilibrium under gravity with a compaction-law"
        " stiffness, a Drucker-Prager cone and Coulomb friction walls"
    );

    #include "addCheckCaseOptions.H"
    #include "setRootCaseLists.H"
    #include "createTime.H"
    #include "createMesh.H"
    #include "readGravitationalAcceleration.H"
    #include "createFields.H"
    #include "readBulkStressControls.H"

    // * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

    label step = 1;
    label sweep = 1;
    label sweepIter = 0;
    label iter = 0;
    bool converged = false;
    bool finalPhase = false;

    Info<< "\nLoad step 1 of " << nLoadSteps << ", stiffness sweep 1" << nl
        << endl;

    while (runTime.loop())
    {
        Info<< "Time = " << runTime.timeName() << nl << endl;
        ++sweepIter;
        ++iter;

        const scalar loadFactor = scalar(step)/nLoadSteps;

        // Equilibrium: implicit laplacian(impK, D), the rest explicit
        fvVectorMatrix DEqn
        (
            fvm::laplacian(impK, D, "laplacian(DD,D)")
          + fvc::div(sigma - impK*gradD, "div(sigma)")
          + loadFactor*rhoBg
        );
        const scalar resD =
            forceResidual(DEqn, loadFactor*mag(rhoBg.value())*gSum(mesh.V()));
        D.storePrevIter();
        DEqn.solve();
        D.relax();

        gradD = fvc::grad(D);

        // Elastic trial of the step's strain increment, returned to the cone,
        // and the plastic strain
        scalar dEpsP = 0;
        scalar epsMax = 0;
        label nYield = updateStress
        (
            law, nu, gradD.primitiveField(), gradD0.primitiveField(),
            sigma0.primitiveField(), epsP0.primitiveField(), E.primitiveField(),
            sigma.primitiveFieldRef(), epsP.primitiveFieldRef(),
            &yielded.primitiveFieldRef(), dEpsP, epsMax
        );
        forAll(sigma.boundaryField(), patchi)
        {
            scalar unused0 = 0, unused1 = 0;
            updateStress
            (
                law, nu, gradD.boundaryField()[patchi],
                gradD0.boundaryField()[patchi], sigma0.boundaryField()[patchi],
                epsP0.boundaryField()[patchi], E.boundaryField()[patchi],
                sigma.boundaryFieldRef()[patchi], epsP.boundaryFieldRef()[patchi],
                nullptr, unused0, unused1
            );
        }
        reduce(nYield, sumOp<label>());
        const scalar resP =
            returnReduce(dEpsP, maxOp<scalar>())
           /max(returnReduce(epsMax, maxOp<scalar>()), SMALL);

        p = -tr(sigma)/3;
        sigmaEq = Foam::sqrt(scalar(1.5))*mag(dev(sigma));

        const scalar maxD = gMax(mag(D.primitiveField()));
        Info<< "Equilibrium residual = " << resD
            << " (load step " << step << " of " << nLoadSteps
            << ", gravity x " << loadFactor << ", sweep " << sweep
            << ", iteration " << sweepIter << ")" << nl
            << "Plastic correction: yielded cells = " << nYield
            << ", residual = " << resP << nl
            << "Coulomb wall faces sticking = " << nStick(D)
            << ", max |D| = " << maxD << " m, max p = " << gMax(p) << " Pa"
            << endl;

        if (!std::isfinite(resD) || !std::isfinite(maxD) || maxD > maxDisplacement)
        {
            runTime.writeNow();
            FatalErrorInFunction
                << "diverged at iteration " << iter << " (load step " << step
                << "): equilibrium residual " << resD << ", max |D| = " << maxD
                << " m (maxDisplacement " << maxDisplacement << " m)"
                << exit(FatalError);
        }

        // A sweep converges to stepTolerance; the last one of the last step
        // goes on to tolerance
        const scalar tol = finalPhase ? tolerance : stepTolerance;
        const scalar tolP =
            finalPhase ? plasticTolerance : max(plasticTolerance, stepTolerance);
        if (sweepIter >= minIterations && resD < tol && resP < tolP)
        {
            // The stiffness at the stress reached: another sweep of the step
            // if it changed by more than stiffnessTolerance
            const scalar dE = stiffnessChange(law, E, sigma);
            Info<< "Load step " << step << ", sweep " << sweep
                << " converged in " << sweepIter << " iterations; stiffness"
                << " change " << dE << endl;

            const label maxSweeps =
                step == 1 ? stiffnessSweeps + 1 : stiffnessSweeps;
            const bool sweepAgain =
                !finalPhase && dE > stiffnessTolerance && sweep < maxSweeps;

            if (sweepAgain)
            {
                ++sweep;
                law.correctE(E, sigma);
                D == D0;
                gradD = gradD0;
                sigma = sigma0;
                epsP = epsP0;
            }
            else if (step == nLoadSteps && resD < tolerance)
            {
                converged = true;
                runTime.writeNow();
                runTime.printExecutionTime(Info);
                break;
            }
            else if (step == nLoadSteps)
            {
                finalPhase = true;
                Info<< "Last sweep: on to tolerance " << tolerance << endl;
            }
            else
            {
                ++step;
                sweep = 1;
                D0 = D;
                sigma0 = sigma;
                gradD0 = gradD;
                epsP0 = epsP;
                startStep(D);
                law.correctE(E, sigma);
            }

            if (!finalPhase)
            {
                sweepIter = 0;
                mu = E/(2*(1 + nu));
                lambdaL = nu*E/((1 + nu)*(1 - 2*nu));
                impK = 2*mu + lambdaL;
                Info<< "\nLoad step " << step << " of " << nLoadSteps
                    << ", stiffness sweep " << sweep << endl;
            }
        }

        runTime.write();
        runTime.printExecutionTime(Info);
    }

    if (!converged)
    {
        runTime.writeNow();
        Info<< "\nbulkStressFoam: not converged at time " << runTime.timeName()
            << " (endTime): load step " << step << " of " << nLoadSteps
            << nl << endl;

        // Exit here: OpenFOAM's argList destructor would end with status 0
        Pstream::exit(2);
    }

    Info<< "\nbulkStressFoam: converged in " << iter << " iterations ("
        << nLoadSteps << " load steps), max p = " << gMax(p) << " Pa, max"
        << " sigmaEq = " << gMax(sigmaEq) << " Pa" << nl << endl;
    Info<< "End\n" << endl;

    return 0;
}


// ************************************************************************* //
