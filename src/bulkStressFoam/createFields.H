// The bulk solid's coefficients (constant/bulkStressProperties)
Info<< "Reading bulkStressProperties\n" << endl;
IOdictionary bulkStressProperties
(
    IOobject
    (
        "bulkStressProperties",
        runTime.constant(),
        mesh,
        IOobject::MUST_READ,
        IOobject::NO_WRITE
    )
);

const bulkElastoPlasticLaw law(bulkStressProperties);
law.report(Info);

const scalar nu = law.nu();
const dimensionedVector rhoBg
(
    "rhoBg",
    dimDensity*g.dimensions(),
    law.rhoB()*g.value()
);

Info<< "Reading field D\n" << endl;
volVectorField D
(
    IOobject
    (
        "D",
        runTime.timeName(),
        mesh,
        IOobject::MUST_READ,
        IOobject::AUTO_WRITE
    ),
    mesh
);

if (gMax(mag(D.primitiveField())) > 0)
{
    FatalErrorInFunction
        << "bulkStressFoam starts from the unloaded bed: the internal field"
        << " of " << D.objectPath() << " must be zero (it has max |D| = "
        << gMax(mag(D.primitiveField())) << " m)"
        << exit(FatalError);
}

// Stress (Cauchy, tension positive) [Pa]
volSymmTensorField sigma
(
    IOobject
    (
        "sigma",
        runTime.timeName(),
        mesh,
        IOobject::NO_READ,
        IOobject::AUTO_WRITE
    ),
    mesh,
    dimensionedSymmTensor(dimPressure, Zero)
);

// Plastic strain [-]
volSymmTensorField epsP
(
    IOobject
    (
        "epsP",
        runTime.timeName(),
        mesh,
        IOobject::NO_READ,
        IOobject::AUTO_WRITE
    ),
    mesh,
    dimensionedSymmTensor(dimless, Zero)
);

// Displacement gradient
volTensorField gradD
(
    IOobject("gradD", runTime.timeName(), mesh),
    fvc::grad(D)
);

// State at the start of the load step
volVectorField D0("D0", D);
volSymmTensorField sigma0("sigma0", sigma);
volTensorField gradD0("gradD0", gradD);
volSymmTensorField epsP0("epsP0", epsP);

// Young's modulus at the current stress and the Lame coefficients [Pa]
volScalarField E
(
    IOobject
    (
        "E",
        runTime.timeName(),
        mesh,
        IOobject::NO_READ,
        IOobject::AUTO_WRITE
    ),
    mesh,
    dimensionedScalar(dimPressure, Zero)
);
{
    // The first sweep of the first step: uniform, at half the weight of the
    // bed's height (the mesh's extent along g)
    const vector gHat(g.value()/max(mag(g.value()), VSMALL));
    const scalarField h(mesh.C().primitiveField() & gHat);
    const scalar height = gMax(h) - gMin(h);
    const scalar pRef = 0.5*law.rhoB()*mag(g.value())*height;
    const scalar E1 = law.E(scalarField(1, pRef))()[0];
    E == dimensionedScalar("E", dimPressure, E1);
    Info<< "First sweep: uniform E = " << E.primitiveField()[0]
        << " Pa (p = " << pRef << " Pa, half the weight of the bed's height "
        << height << " m)" << nl << endl;
}

volScalarField mu("mu", E/(2*(1 + nu)));
volScalarField lambdaL("lambdaL", nu*E/((1 + nu)*(1 - 2*nu)));

// Implicit stiffness 2 mu + lambda, registered for the boundary conditions
volScalarField impK
(
    IOobject("impK", runTime.timeName(), mesh),
    2*mu + lambdaL
);

// Derived fields, compressive stresses positive [Pa]
volScalarField p
(
    IOobject
    (
        "p",
        runTime.timeName(),
        mesh,
        IOobject::NO_READ,
        IOobject::AUTO_WRITE
    ),
    -tr(sigma)/3
);

volScalarField sigmaEq
(
    IOobject
    (
        "sigmaEq",
        runTime.timeName(),
        mesh,
        IOobject::NO_READ,
        IOobject::AUTO_WRITE
    ),
    Foam::sqrt(scalar(1.5))*mag(dev(sigma))
);

volScalarField yielded
(
    IOobject
    (
        "yielded",
        runTime.timeName(),
        mesh,
        IOobject::NO_READ,
        IOobject::AUTO_WRITE
    ),
    mesh,
    dimensionedScalar(dimless, Zero)
);

mesh.setFluxRequired(D.name());
