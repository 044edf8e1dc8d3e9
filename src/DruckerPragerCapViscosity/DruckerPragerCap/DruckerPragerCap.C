/*---------------------------------------------------------------------------*\
  =========                 |
  \\      /  F ield         | foam-bulk: bulk solids in OpenFOAM
   \\    /   O peration     |
    \\  /    A nd           | Built against OpenFOAM v1912 (openfoam.com)
     \\/     M anipulation  |
-------------------------------------------------------------------------------
License
    GNU General Public License v3 or later, as OpenFOAM.

\*---------------------------------------------------------------------------*/

#include "DruckerPragerCap.H"
#include "addToRunTimeSelectionTable.H"
#include "surfaceFields.H"
#include "fvMatrices.H"
#include "fvmSup.H"
#include "fvcDiv.H"
#include "fvcSurfaceIntegrate.H"
#include "gaussConvectionScheme.H"
#include "upwind.H"
#include "zeroGradientFvPatchFields.H"
#include "inletOutletFvPatchFields.H"
#include "fvmLaplacian.H"

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

namespace Foam
{
namespace viscosityModels
{
    defineTypeNameAndDebug(DruckerPragerCap, 0);

    addToRunTimeSelectionTable
    (
        viscosityModel,
        DruckerPragerCap,
        dictionary
    );
}
}


const Foam::Enum
<
    Foam::viscosityModels::DruckerPragerCap::stateType
>
Foam::viscosityModels::DruckerPragerCap::stateTypeNames
({
    { stateType::critical, "critical" },
    { stateType::density, "density" },
    { stateType::history, "history" },
});


// * * * * * * * * * * * * * * * Local Functions * * * * * * * * * * * * * * //

namespace
{

using Foam::scalar;

//- Read a scalar coefficient and check lower <= value (or < when strict);
//  FatalIOError naming the keyword, the value and the allowed range
scalar readChecked
(
    const Foam::dictionary& dict,
    const Foam::word& key,
    const bool required,
    const scalar deflt,
    const scalar lower,
    const bool strict,
    const scalar upper = Foam::GREAT
)
{
    if (!required && !dict.found(key))
    {
        return deflt;
    }
    if (required && !dict.found(key))
    {
        FatalIOErrorInFunction(dict)
            << "DruckerPragerCap: keyword " << key
            << " is missing; it is required here"
            << Foam::exit(Foam::FatalIOError);
    }

    const scalar value = dict.get<scalar>(key);
    const bool below = strict ? !(value > lower) : !(value >= lower);

    if (below || value > upper || !std::isfinite(value))
    {
        FatalIOErrorInFunction(dict)
            << "DruckerPragerCap: keyword " << key << " = " << value
            << " is out of range: expected " << (strict ? "> " : ">= ")
            << lower;
        if (upper < Foam::GREAT)
        {
            Foam::FatalIOError << " and <= " << upper;
        }
        Foam::FatalIOError << Foam::exit(Foam::FatalIOError);
    }

    return value;
}

//- Solve with the fvSolution entry of the field if there is one, else with
//  the given solver and preconditioner to 1e-10 (a case need not list it)
void solveField
(
    Foam::fvScalarMatrix& eqn,
    const Foam::fvMesh& mesh,
    const Foam::word& name,
    const Foam::word& solver,
    const Foam::word& preconditioner
)
{
    if (mesh.solutionDict().subOrEmptyDict("solvers").found(name))
    {
        eqn.solve(mesh.solverDict(name));
        return;
    }
    Foam::dictionary controls;
    controls.add("solver", solver);
    controls.add("preconditioner", preconditioner);
    controls.add("tolerance", 1e-10);
    controls.add("relTol", 0.0);
    eqn.solve(controls);
}

} // End anonymous namespace


// * * * * * * * * * * * * Private Member Functions  * * * * * * * * * * * * //

void Foam::viscosityModels::DruckerPragerCap::readCoeffs()
{
    coeffs_ = viscosityProperties_.optionalSubDict(typeName + "Coeffs");
    const dictionary& d = coeffs_;

    rhoB_ = readChecked(d, "rhoB", true, 0, 0, true);
    tanPhiBeta_ = readChecked(d, "tanPhiBeta", true, 0, 0, false);
    d0_ = readChecked(d, "d0", true, 0, 0, false);
    md_ = readChecked(d, "md", false, 0, 0, false);

    const word stateName(d.getOrDefault<word>("state", "critical"));
    if (!stateTypeNames.found(stateName))
    {
        FatalIOErrorInFunction(d)
            << "DruckerPragerCap: keyword state = " << stateName
            << " is unknown: expected one of " << stateTypeNames.sortedToc()
            << exit(FatalIOError);
    }
    state_ = stateTypeNames.get(stateName);

    p0_ = readChecked(d, "p0", false, 1000, 0, true);

    const bool densityState = (state_ == stateType::density);
    rhoB0_ = readChecked(d, "rhoB0", densityState, 0, 0, true);
    rhoS_ = readChecked(d, "rhoS", densityState, 0, 0, true);
    Gamma_ = readChecked(d, "Gamma", densityState, 0, 0, true);

    cap_ = d.getOrDefault<Switch>("cap", true);
    // The cap is reached only where p > p_e, never in the critical state
    const bool capUsed = cap_ && state_ != stateType::critical;
    R0_ = readChecked(d, "R0", capUsed, 1, 0, true);
    GammaR_ = readChecked(d, "GammaR", false, 0, -GREAT, false);

    eta_ = readChecked(d, "eta", false, 0, 0, false);
    nuMax_ = readChecked(d, "nuMax", true, 0, 0, true);
    gammaDotMin_ = readChecked(d, "gammaDotMin", false, 1e-6, 0, true);
    pMin_ = readChecked(d, "pMin", false, 0, 0, false);
    nuRelax_ = readChecked(d, "nuRelax", false, 1, 0, true, 1);
    nuRelaxMin_ = readChecked(d, "nuRelaxMin", false, nuRelax_, 0, true, nuRelax_);
    nuRelaxStall_ = label
    (
        readChecked(d, "nuRelaxStall", false, 200, 0, false)
    );
    lengthScale_ = readChecked(d, "lengthScale", false, 0, 0, false);

    writeFields_ = d.getOrDefault<Switch>("writeFields", false);
    pName_ = d.getOrDefault<word>("pName", "p");
}


void Foam::viscosityModels::DruckerPragerCap::makeFields()
{
    const fvMesh& mesh = U_.mesh();
    const word& timeName = U_.time().timeName();
    const IOobject::writeOption wOpt =
        writeFields_ ? IOobject::AUTO_WRITE : IOobject::NO_WRITE;

    if
    (
        !pe_.valid()
     && (state_ == stateType::history || writeFields_)
    )
    {
        IOobject io
        (
            "pe",
            timeName,
            mesh,
            IOobject::MUST_READ,
            state_ == stateType::history ? IOobject::AUTO_WRITE : wOpt
        );

        if (state_ == stateType::history && io.typeHeaderOk<volScalarField>(true))
        {
            // Restart: p_e is carried over from the written field
            pe_.reset(new volScalarField(io, mesh));
        }
        else
        {
            io.readOpt() = IOobject::NO_READ;
            // material entering (the fill's top) brings the p_e that
            // updateHistory sets; where it leaves or slides along a wall,
            // zero gradient. Constraint patches (wedge, empty, processor,
            // ...) keep their own type.
            wordList types
            (
                mesh.boundary().size(),
                state_ == stateType::history
              ? inletOutletFvPatchScalarField::typeName
              : zeroGradientFvPatchScalarField::typeName
            );
            forAll(types, patchi)
            {
                const word& patchType = mesh.boundary()[patchi].type();
                if (polyPatch::constraintType(patchType))
                {
                    types[patchi] = patchType;
                }
            }
            pe_.reset
            (
                new volScalarField
                (
                    io,
                    mesh,
                    dimensionedScalar(dimPressure, Zero),
                    types
                )
            );
            if (state_ == stateType::history)
            {
                pe_.ref() = max(pressurePa(), dimensionedScalar("pMin", dimPressure, pMin_));
                pe_.ref().correctBoundaryConditions();
            }
        }
    }

    if (writeFields_ && !q0_.valid())
    {
        q0_.reset
        (
            new volScalarField
            (
                IOobject("q0", timeName, mesh, IOobject::NO_READ, wOpt),
                mesh,
                dimensionedScalar(dimPressure, Zero)
            )
        );
        yielded_.reset
        (
            new volScalarField
            (
                IOobject("yielded", timeName, mesh, IOobject::NO_READ, wOpt),
                mesh,
                dimensionedScalar(dimless, Zero)
            )
        );
    }
}


Foam::tmp<Foam::volScalarField>
Foam::viscosityModels::DruckerPragerCap::pressurePa() const
{
    const fvMesh& mesh = U_.mesh();

    if (!mesh.foundObject<volScalarField>(pName_))
    {
        // Some solvers construct the transport model before p: start from 0
        return volScalarField::New
        (
            "pPa",
            mesh,
            dimensionedScalar(dimPressure, Zero)
        );
    }

    const volScalarField& p = mesh.lookupObject<volScalarField>(pName_);

    if (p.dimensions() == dimPressure)
    {
        return tmp<volScalarField>(new volScalarField("pPa", p));
    }
    if (p.dimensions() == dimPressure/dimDensity)
    {
        // Kinematic pressure (simpleFoam, pimpleFoam): p [Pa] = rhoB * p
        return volScalarField::New
        (
            "pPa",
            dimensionedScalar("rhoB", dimDensity, rhoB_)*p
        );
    }

    FatalErrorInFunction
        << "DruckerPragerCap: pressure field " << pName_
        << " has dimensions " << p.dimensions()
        << ": expected " << dimPressure << " (Pa) or "
        << dimPressure/dimDensity << " (kinematic)"
        << exit(FatalError);

    return nullptr;
}


Foam::tmp<Foam::volScalarField>
Foam::viscosityModels::DruckerPragerCap::peField
(
    const volScalarField& pPa
) const
{
    if (state_ == stateType::density)
    {
        // eq 5 inverted: p_e = p0 exp((rhoB - rhoB0)/(rhoS Gamma))
        const scalar pe = max
        (
            p0_*Foam::exp((rhoB_ - rhoB0_)/(rhoS_*Gamma_)),
            pMin_
        );
        return volScalarField::New
        (
            "pe",
            U_.mesh(),
            dimensionedScalar("pe", dimPressure, pe)
        );
    }

    // critical: steady-state flow, p_e = max(p, pMin)
    return volScalarField::New
    (
        "pe",
        max(pPa, dimensionedScalar("pMin", dimPressure, pMin_))
    );
}


void Foam::viscosityModels::DruckerPragerCap::updateHistory
(
    const volScalarField& pPa
)
{
    const fvMesh& mesh = U_.mesh();
    volScalarField& pe = pe_.ref();

    // Material entering (the fill's top) has the pressure of the layer it
    // enters: p_e = max(p, pMin) of the boundary cells
    volScalarField::Boundary& peBf = pe.boundaryFieldRef();
    forAll(peBf, patchi)
    {
        if (isA<inletOutletFvPatchScalarField>(peBf[patchi]))
        {
            refCast<inletOutletFvPatchScalarField>(peBf[patchi]).refValue() =
                max(pPa.boundaryField()[patchi].patchInternalField(), pMin_);
        }
    }

    // Carry p_e with the flow: implicit Euler in (pseudo) time with upwind
    // convection. In a transient run the time step is the run's and starts
    // from the last step's p_e (its old time), so that each outer (PIMPLE)
    // iteration of a step carries p_e over dt from the same start, not over
    // one more dt each. In a steady run the pseudo time step is local, a
    // cell's transit time (its outflow over its volume), so that p_e moves on
    // by about a cell per iteration wherever the flow is, however slow; with
    // deltaT (1 s) it would take the transit time of the whole silo in
    // iterations (7000 at 1 mm/s over 7 m). A cell with almost no flow gets at
    // most 1e6 deltaT. The fixed point is the same either way: p_e is the
    // upwind transport of its upstream value, or p where p is larger.
    const volScalarField peOld("peOld", mesh.steady() ? pe : pe.oldTime());
    volScalarField rDeltaT
    (
        IOobject
        (
            "rDeltaTpe",
            mesh.time().timeName(),
            mesh,
            IOobject::NO_READ,
            IOobject::NO_WRITE,
            false
        ),
        mesh,
        dimensionedScalar("rDeltaT", dimless/dimTime, 1.0/U_.time().deltaTValue()),
        zeroGradientFvPatchScalarField::typeName
    );
    if (mesh.steady())
    {
        // sum of |phi| over the faces is twice the outflow of an
        // incompressible cell
        const scalarField rTransit
        (
            0.5*fvc::surfaceSum(mag(phi_))().primitiveField()/mesh.V().field()
        );
        rDeltaT.primitiveFieldRef() =
            max(rTransit, 1e-6/U_.time().deltaTValue());
        rDeltaT.correctBoundaryConditions();
    }

    fv::gaussConvectionScheme<scalar> convection
    (
        mesh,
        phi_,
        tmp<surfaceInterpolationScheme<scalar>>
        (
            new upwind<scalar>(mesh, phi_)
        )
    );

    fvScalarMatrix peEqn
    (
        fvm::Sp(rDeltaT, pe)
      + convection.fvmDiv(phi_, pe)
      - fvm::Sp(fvc::div(phi_), pe)
     ==
        rDeltaT*peOld
    );

    solveField(peEqn, mesh, pe.name(), "PBiCGStab", "DILU");

    // p_e is the largest p the parcel has seen
    pe = max(pe, max(pPa, dimensionedScalar("pMin", dimPressure, pMin_)));
    pe.correctBoundaryConditions();
}


Foam::tmp<Foam::volScalarField>
Foam::viscosityModels::DruckerPragerCap::calcQ0
(
    const volScalarField& pPa,
    const volScalarField& pe
) const
{
    auto values = [this](const scalarField& p, const scalarField& pE)
    {
        tmp<scalarField> tq(new scalarField(p.size(), Zero));
        scalarField& q = tq.ref();

        forAll(q, i)
        {
            // eq 6: equivalent cohesion hardens with p_e
            const scalar d = d0_ + md_*pE[i];

            if (!cap_ || p[i] <= pE[i])
            {
                // eq 3: the cone; never negative (tension leaves at most d)
                q[i] = max(d + p[i]*tanPhiBeta_, scalar(0));
            }
            else
            {
                // eq 7: cap shape; kept positive so that eq 4 stays finite
                const scalar R = max
                (
                    R0_ + GammaR_*Foam::log(max(pE[i], VSMALL)/p0_),
                    1e-12
                );
                // eq 4: the ellipse from the top of the cone at p_e down to
                // q0 = 0 at p = p_e + R (d + p_e tan phi_beta); 0 beyond
                const scalar qe = max(d + pE[i]*tanPhiBeta_, scalar(0));
                const scalar radicand = sqr(R*qe) - sqr(p[i] - pE[i]);
                q[i] = radicand > 0 ? Foam::sqrt(radicand)/R : 0;
            }
        }
        return tq;
    };

    tmp<volScalarField> tq0 = volScalarField::New
    (
        "q0",
        U_.mesh(),
        dimensionedScalar(dimPressure, Zero)
    );
    volScalarField& q0 = tq0.ref();

    q0.primitiveFieldRef() = values(pPa.primitiveField(), pe.primitiveField());

    volScalarField::Boundary& q0Bf = q0.boundaryFieldRef();
    forAll(q0Bf, patchi)
    {
        q0Bf[patchi] = values
        (
            pPa.boundaryField()[patchi],
            pe.boundaryField()[patchi]
        );
    }

    return tq0;
}


Foam::tmp<Foam::volScalarField>
Foam::viscosityModels::DruckerPragerCap::gammaDot() const
{
    if (!(lengthScale_ > 0))
    {
        return strainRate();
    }

    // gammaDot_l - l^2 laplacian(gammaDot_l) = gammaDot, zero gradient at
    // walls and outlets (wedge and empty patches keep their own type)
    const fvMesh& mesh = U_.mesh();
    const tmp<volScalarField> tlocal = strainRate();
    tmp<volScalarField> tsmooth
    (
        new volScalarField
        (
            IOobject
            (
                "gammaDotSmooth",
                mesh.time().timeName(),
                mesh,
                IOobject::NO_READ,
                IOobject::NO_WRITE,
                false  // not registered: a temporary of each update
            ),
            mesh,
            dimensionedScalar(dimless/dimTime, Zero),
            zeroGradientFvPatchScalarField::typeName
        )
    );
    volScalarField& smooth = tsmooth.ref();
    smooth.primitiveFieldRef() = tlocal().primitiveField();
    smooth.correctBoundaryConditions();

    fvScalarMatrix eqn
    (
        fvm::Sp(dimensionedScalar("one", dimless, 1.0), smooth)
      - fvm::laplacian
        (
            dimensionedScalar("lSqr", dimArea, sqr(lengthScale_)),
            smooth
        )
     ==
        tlocal()
    );

    solveField(eqn, mesh, smooth.name(), "PCG", "DIC");

    // at least the local rate: the smoothing spreads the flow's fluidity into
    // the material about it but never stiffens a cell beyond its own yield
    // (with the smoothed rate alone, cells straining faster than their
    // surroundings carry stresses above yield: with a uniform outlet velocity
    // the outlet went into tension and the runs diverged once l was resolved;
    // with the flow's own outlet profile they converge, but the switch at a
    // sharp corner grows faster with the mesh)
    smooth = max(smooth, tlocal());

    return tsmooth;
}


Foam::tmp<Foam::volScalarField>
Foam::viscosityModels::DruckerPragerCap::calcNu()
{
    const tmp<volScalarField> tpPa = pressurePa();
    const volScalarField& pPa = tpPa();

    const tmp<volScalarField> tpe =
        state_ == stateType::history
      ? tmp<volScalarField>(pe_())
      : peField(pPa);

    const tmp<volScalarField> tq0 = calcQ0(pPa, tpe());

    // eq 2 with the strain-rate floor: nu = (q0/(sqrt(3) gammaDot) + eta)/rhoB
    const volScalarField nuPlastic
    (
        (
            tq0()
           /(
                Foam::sqrt(3.0)
               *max
                (
                    gammaDot(),
                    dimensionedScalar("gammaDotMin", dimless/dimTime, gammaDotMin_)
                )
            )
          + dimensionedScalar("eta", dimPressure*dimTime, eta_)
        )
       /dimensionedScalar("rhoB", dimDensity, rhoB_)
    );

    const dimensionedScalar nuMax("nuMax", dimViscosity, nuMax_);

    if (writeFields_)
    {
        q0_.ref() = tq0();
        yielded_.ref() = pos0(nuMax - nuPlastic);
        if (state_ != stateType::history)
        {
            pe_.ref() = tpe();
        }
    }

    return volScalarField::New("nuNew", min(nuMax, nuPlastic));
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::viscosityModels::DruckerPragerCap::DruckerPragerCap
(
    const word& name,
    const dictionary& viscosityProperties,
    const volVectorField& U,
    const surfaceScalarField& phi
)
:
    viscosityModel(name, viscosityProperties, U, phi),
    coeffs_(),
    rhoB_(1),
    tanPhiBeta_(0),
    d0_(0),
    md_(0),
    state_(stateType::critical),
    rhoB0_(0),
    rhoS_(0),
    Gamma_(0),
    p0_(1000),
    cap_(true),
    R0_(1),
    GammaR_(0),
    eta_(0),
    nuMax_(1),
    gammaDotMin_(1e-6),
    pMin_(0),
    nuRelax_(1),
    nuRelaxMin_(1),
    nuRelaxStall_(200),
    adaptive_(false),
    bestUpdate_(GREAT),
    sinceBest_(0),
    cellRelax_(),
    lastUpdate_(),
    lengthScale_(0),
    writeFields_(false),
    pName_("p"),
    nu_
    (
        IOobject
        (
            name,
            U_.time().timeName(),
            U_.db(),
            IOobject::NO_READ,
            IOobject::AUTO_WRITE
        ),
        U_.mesh(),
        dimensionedScalar(dimViscosity, Zero)
    )
{
    readCoeffs();
    makeFields();
    nu_ = calcNu();

    Info<< "DruckerPragerCap: state " << stateTypeNames[state_]
        << ", cap " << (cap_ && state_ != stateType::critical ? "on" : "off")
        << ", rhoB " << rhoB_ << " kg/m3, tanPhiBeta " << tanPhiBeta_
        << ", d0 " << d0_ << " Pa, md " << md_
        << ", nuMax " << nuMax_ << " m2/s" << endl;
}


// * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * * //

void Foam::viscosityModels::DruckerPragerCap::correct()
{
    if (state_ == stateType::history)
    {
        updateHistory(pressurePa());
    }

    tmp<volScalarField> tnuNew = calcNu();

    if (nuRelaxMin_ < nuRelax_ && !adaptive_)
    {
        // The adaptive relaxation starts once the relative nu update has not
        // fallen to 0.9 of its lowest for nuRelaxStall corrections
        const scalar update =
            gSum(mag(tnuNew().primitiveField() - nu_.primitiveField()))
           /max(gSum(nu_.primitiveField()), VSMALL);
        if (nuRelaxStall_ == 0)
        {
            adaptive_ = true;
        }
        else if (update < 0.9*bestUpdate_)
        {
            bestUpdate_ = update;
            sinceBest_ = 0;
        }
        else if (++sinceBest_ >= nuRelaxStall_)
        {
            adaptive_ = true;
            Info<< "DruckerPragerCap: adaptive relaxation on at time "
                << U_.time().timeName() << ": the relative nu update (" << update
                << ") has not fallen below 0.9 of its lowest (" << bestUpdate_
                << ") for " << nuRelaxStall_ << " corrections" << endl;
        }
    }

    if (adaptive_)
    {
        relaxAdaptive(tnuNew());
    }
    else if (nuRelax_ < 1)
    {
        nu_ = nuRelax_*tnuNew() + (1 - nuRelax_)*nu_;
    }
    else
    {
        nu_ = tnuNew;
    }
}


void Foam::viscosityModels::DruckerPragerCap::relaxAdaptive
(
    const volScalarField& nuNew
)
{
    const scalarField& nuNewI = nuNew.primitiveField();
    const scalarField& nuI = nu_.primitiveField();
    if (cellRelax_.size() != nuI.size())
    {
        cellRelax_.setSize(nuI.size(), nuRelax_);
        lastUpdate_.setSize(nuI.size(), Zero);
    }

    // The boundary values as with the one factor nuRelax
    volScalarField relaxed(nuRelax_*nuNew + (1 - nuRelax_)*nu_);
    scalarField& relaxedI = relaxed.primitiveFieldRef();
    label damped = 0;
    forAll(nuI, celli)
    {
        const scalar update = nuNewI[celli] - nuI[celli];
        scalar& f = cellRelax_[celli];
        f = update*lastUpdate_[celli] < 0
          ? max(nuRelaxMin_, 0.5*f)
          : min(nuRelax_, 1.2*f);
        if (f < nuRelax_)
        {
            ++damped;
        }
        lastUpdate_[celli] = update;
        relaxedI[celli] = nuI[celli] + f*update;
    }
    nu_ = relaxed;

    if (U_.time().writeTime())
    {
        Info<< "DruckerPragerCap: adaptive relaxation: "
            << returnReduce(damped, sumOp<label>())
            << " cells below nuRelax " << nuRelax_ << endl;
    }
}


bool Foam::viscosityModels::DruckerPragerCap::read
(
    const dictionary& viscosityProperties
)
{
    viscosityModel::read(viscosityProperties);
    readCoeffs();
    makeFields();

    return true;
}


// ************************************************************************* //
