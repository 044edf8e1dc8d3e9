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
#include "solveOrDefault.H"
#include "checkedRead.H"
#include "fvmSup.H"
#include "fvmLaplacian.H"
#include "zeroGradientFvPatchFields.H"

#include <cmath>
#include <functional>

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


const Foam::Enum
<
    Foam::viscosityModels::DruckerPragerCap::rheologyType
>
Foam::viscosityModels::DruckerPragerCap::rheologyTypeNames
({
    { rheologyType::druckerPrager, "druckerPrager" },
    { rheologyType::muI, "muI" },
});


// * * * * * * * * * * * * Private Member Functions  * * * * * * * * * * * * //

void Foam::viscosityModels::DruckerPragerCap::readCoeffs()
{
    coeffs_ = viscosityProperties_.optionalSubDict(typeName + "Coeffs");
    phase_.read(coeffs_);
    readYieldCoeffs(coeffs_);
    readStateCoeffs(coeffs_);
    readFlowCoeffs(coeffs_);
    readRheologyCoeffs(coeffs_);
}


void Foam::viscosityModels::DruckerPragerCap::readYieldCoeffs
(
    const dictionary& d
)
{
    using namespace checkedRead;
    if (phase_.twoPhase())
    {
        // The mixture's density of the phase is the bulk density
        const scalar rho = phase_.phaseRho();
        rhoB_ = getCheckedOrDefault(d, "rhoB", rho, above(0), "> 0");
        if (mag(rhoB_ - rho) > 1e-12*rho)
        {
            FatalIOErrorInFunction(d)
                << "DruckerPragerCap: keyword rhoB = " << rhoB_
                << " differs from the phase's rho = " << rho
                << ": expected the same bulk density (or rhoB left out)"
                << exit(FatalIOError);
        }
    }
    else
    {
        rhoB_ = getChecked(d, "rhoB", above(0), "> 0");
    }
    tanPhiBeta_ = getChecked(d, "tanPhiBeta", atLeast(0), ">= 0");
    d0_ = getChecked(d, "d0", atLeast(0), ">= 0");
    md_ = getCheckedOrDefault(d, "md", 0, atLeast(0), ">= 0");

    state_ = getEnum(d, "state", stateTypeNames, stateType::critical);
    p0_ = getCheckedOrDefault(d, "p0", 1000, above(0), "> 0");
    cap_ = d.getOrDefault<Switch>("cap", true);
}


void Foam::viscosityModels::DruckerPragerCap::readRheologyCoeffs
(
    const dictionary& d
)
{
    rheology_ = checkedRead::getEnum
    (
        d,
        "rheology",
        rheologyTypeNames,
        rheologyType::druckerPrager
    );

    // mu_s: the cone's own slope, q0 = d + sqrt(3) mu_s p at I -> 0
    const scalar muS = tanPhiBeta_/Foam::sqrt(3.0);
    if (rheology_ != rheologyType::muI)
    {
        friction_.clear();
    }
    else if (friction_.valid())
    {
        friction_->read(d, muS);
    }
    else
    {
        friction_.reset(new muIFriction(d, muS));
    }
}


void Foam::viscosityModels::DruckerPragerCap::readStateCoeffs
(
    const dictionary& d
)
{
    using namespace checkedRead;
    rhoB0_ = 0;
    rhoS_ = 0;
    Gamma_ = 0;
    if (state_ == stateType::density)
    {
        rhoB0_ = getChecked(d, "rhoB0", above(0), "> 0");
        rhoS_ = getChecked(d, "rhoS", above(0), "> 0");
        Gamma_ = getChecked(d, "Gamma", above(0), "> 0");
    }

    R0_ = 1;
    GammaR_ = 0;
    if (capOn())
    {
        R0_ = getChecked(d, "R0", above(0), "> 0");
        GammaR_ = getCheckedOrDefault(d, "GammaR", 0, finite(), "finite");
    }
}


void Foam::viscosityModels::DruckerPragerCap::readFlowCoeffs
(
    const dictionary& d
)
{
    using namespace checkedRead;
    eta_ = getCheckedOrDefault(d, "eta", 0, atLeast(0), ">= 0");
    nuMax_ = getChecked(d, "nuMax", above(0), "> 0");
    gammaDotMin_ =
        getCheckedOrDefault(d, "gammaDotMin", 1e-6, above(0), "> 0");
    pMin_ = getCheckedOrDefault(d, "pMin", 0, atLeast(0), ">= 0");

    nuRelax_ = getCheckedOrDefault(d, "nuRelax", 1, fraction(1), "> 0 and <= 1");
    nuRelaxMin_ = getCheckedOrDefault
    (
        d,
        "nuRelaxMin",
        nuRelax_,
        fraction(nuRelax_),
        "> 0 and <= " + Foam::name(nuRelax_)
    );
    nuRelaxStall_ = d.getCheckOrDefault<label>
    (
        "nuRelaxStall",
        200,
        expect<label>(d, "nuRelaxStall", [](label n){ return n >= 0; }, ">= 0")
    );

    lengthScale_ =
        getCheckedOrDefault(d, "lengthScale", 0, atLeast(0), ">= 0");
    writeFields_ = d.getOrDefault<Switch>("writeFields", false);
    pName_ = d.getOrDefault<word>("pName", "p");
}


bool Foam::viscosityModels::DruckerPragerCap::written(const word& name) const
{
    return IOobject
    (
        name,
        U_.time().timeName(),
        U_.mesh(),
        IOobject::MUST_READ
    ).typeHeaderOk<volScalarField>(true);
}


Foam::autoPtr<Foam::volScalarField>
Foam::viscosityModels::DruckerPragerCap::newWrittenField
(
    const word& name,
    const dimensionSet& dims,
    const wordList& patchTypes
) const
{
    const fvMesh& mesh = U_.mesh();
    const IOobject io
    (
        name,
        U_.time().timeName(),
        mesh,
        IOobject::NO_READ,
        IOobject::AUTO_WRITE
    );
    const dimensionedScalar zero(dims, Zero);

    if (patchTypes.empty())
    {
        return autoPtr<volScalarField>(new volScalarField(io, mesh, zero));
    }
    return autoPtr<volScalarField>
    (
        new volScalarField(io, mesh, zero, patchTypes)
    );
}


void Foam::viscosityModels::DruckerPragerCap::makeFields()
{
    const fvMesh& mesh = U_.mesh();

    if (state_ == stateType::history)
    {
        if (!history_.valid())
        {
            pe_.clear();
            history_.reset(new peHistory(phi_, pressurePa(), pMin_));
        }
        history_->setPMin(pMin_);
    }
    else
    {
        history_.clear();
    }

    if (relaxation_.valid())
    {
        relaxation_->setCoeffs(nuRelax_, nuRelaxMin_, nuRelaxStall_);
    }
    else
    {
        relaxation_.reset
        (
            new nuRelaxation(mesh, nuRelax_, nuRelaxMin_, nuRelaxStall_)
        );
    }

    if (!phase_.correctsPressure() || !writeFields_)
    {
        pEff_.clear();
    }
    if (!friction_.valid() || !writeFields_)
    {
        inertialNumber_.clear();
        muI_.clear();
    }

    if (!writeFields_)
    {
        return;
    }

    if (!history_.valid() && !pe_.valid())
    {
        // Zero gradient where the patch is not a constraint patch
        wordList types
        (
            mesh.boundary().size(),
            zeroGradientFvPatchScalarField::typeName
        );
        forAll(types, patchi)
        {
            const word& patchType = mesh.boundary()[patchi].type();
            if (polyPatch::constraintType(patchType))
            {
                types[patchi] = patchType;
            }
        }
        pe_ = newWrittenField("pe", dimPressure, types);
    }

    if (!q0_.valid())
    {
        q0_ = newWrittenField("q0", dimPressure);
        yielded_ = newWrittenField("yielded", dimless);
    }

    if (phase_.correctsPressure() && !pEff_.valid())
    {
        pEff_ = newWrittenField("pEff", dimPressure);
    }

    if (friction_.valid() && !inertialNumber_.valid())
    {
        inertialNumber_ = newWrittenField("inertialNumber", dimless);
        muI_ = newWrittenField("muI", dimless);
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

    tmp<volScalarField> tpPa;
    if (p.dimensions() == dimPressure)
    {
        tpPa = tmp<volScalarField>(new volScalarField("pPa", p));
    }
    else if (p.dimensions() == dimPressure/dimDensity)
    {
        // Kinematic pressure (simpleFoam, pimpleFoam): p [Pa] = rhoB * p
        tpPa = volScalarField::New
        (
            "pPa",
            dimensionedScalar("rhoB", dimDensity, rhoB_)*p
        );
    }
    else
    {
        FatalErrorInFunction
            << "DruckerPragerCap: pressure field " << pName_
            << " has dimensions " << p.dimensions()
            << ": expected " << dimPressure << " (Pa) or "
            << dimPressure/dimDensity << " (kinematic)"
            << exit(FatalError);
    }

    // In a mixture with air: the effective pressure, without the air's
    phase_.effectivePressure(tpPa.ref(), pMin_);

    return tpPa;
}


Foam::tmp<Foam::volScalarField>
Foam::viscosityModels::DruckerPragerCap::peField
(
    const volScalarField& pPa
) const
{
    if (history_.valid())
    {
        return tmp<volScalarField>(history_->pe());
    }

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


Foam::tmp<Foam::volScalarField>
Foam::viscosityModels::DruckerPragerCap::calcQ0
(
    const volScalarField& pPa,
    const volScalarField& pe,
    const volScalarField& gammaDot
) const
{
    auto values = [this]
    (
        const scalarField& p,
        const scalarField& pE,
        const scalarField& g
    )
    {
        tmp<scalarField> tq(new scalarField(p.size(), Zero));
        scalarField& q = tq.ref();

        forAll(q, i)
        {
            // eq 6: equivalent cohesion hardens with p_e
            const scalar d = d0_ + md_*pE[i];

            // The cone's slope: tan(phi_beta) (eq 3), or sqrt(3) mu(I) in
            // the rheology muI (Jop et al. 2006, Barker & Gray 2017)
            const scalar slope = friction_.valid()
              ? Foam::sqrt(3.0)*friction_->mu(friction_->I(g[i], p[i]))
              : tanPhiBeta_;

            if (!cap_ || p[i] <= pE[i])
            {
                // eq 3: the cone; never negative (tension leaves at most d)
                q[i] = max(d + p[i]*slope, scalar(0));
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
                // q0 = 0 at p = p_e + R (d + p_e slope); 0 beyond
                const scalar qe = max(d + pE[i]*slope, scalar(0));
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

    q0.primitiveFieldRef() = values
    (
        pPa.primitiveField(),
        pe.primitiveField(),
        gammaDot.primitiveField()
    );

    volScalarField::Boundary& q0Bf = q0.boundaryFieldRef();
    forAll(q0Bf, patchi)
    {
        q0Bf[patchi] = values
        (
            pPa.boundaryField()[patchi],
            pe.boundaryField()[patchi],
            gammaDot.boundaryField()[patchi]
        );
    }

    if (phase_.weighted())
    {
        // The yield stress only where there is powder (powderPhase)
        q0 *= phase_.yieldFraction();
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
                false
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

    solveOrDefault(eqn, "PCG", "DIC");

    // At least the local rate: the smoothing spreads the flow's fluidity
    // into the material about it but never stiffens a cell beyond its own
    // yield (cells straining faster than their surroundings would otherwise
    // carry stresses above yield)
    smooth = max(smooth, tlocal());

    return tsmooth;
}


Foam::tmp<Foam::volScalarField>
Foam::viscosityModels::DruckerPragerCap::calcNu()
{
    const tmp<volScalarField> tpPa = pressurePa();
    const volScalarField& pPa = tpPa();

    const tmp<volScalarField> tpe = peField(pPa);

    // The strain rate of eq 2 with its floor
    const volScalarField gammaDotFloored
    (
        max
        (
            gammaDot(),
            dimensionedScalar("gammaDotMin", dimless/dimTime, gammaDotMin_)
        )
    );

    const tmp<volScalarField> tq0 = calcQ0(pPa, tpe(), gammaDotFloored);

    // eq 2 with the strain-rate floor: nu = (q0/(sqrt(3) gammaDot) + eta)/rhoB
    const volScalarField nuPlastic
    (
        (
            tq0()/(Foam::sqrt(3.0)*gammaDotFloored)
          + dimensionedScalar("eta", dimPressure*dimTime, eta_)
        )
       /dimensionedScalar("rhoB", dimDensity, rhoB_)
    );

    const dimensionedScalar nuMax("nuMax", dimViscosity, nuMax_);

    if (writeFields_)
    {
        writtenFields(pPa, tq0(), tpe(), gammaDotFloored);
        yielded_.ref() = pos0(nuMax - nuPlastic);
    }

    return volScalarField::New("nuNew", min(nuMax, nuPlastic));
}


void Foam::viscosityModels::DruckerPragerCap::writtenFields
(
    const volScalarField& pPa,
    const volScalarField& q0,
    const volScalarField& pe,
    const volScalarField& gammaDot
)
{
    q0_.ref() = q0;
    if (pe_.valid())
    {
        pe_.ref() = pe;
    }
    if (pEff_.valid())
    {
        pEff_.ref() = pPa;
    }
    if (inertialNumber_.valid())
    {
        // I and mu(I) of the cells (the boundary values are not written)
        scalarField& I = inertialNumber_.ref().primitiveFieldRef();
        scalarField& mu = muI_.ref().primitiveFieldRef();
        forAll(I, i)
        {
            I[i] = friction_->I(gammaDot[i], pPa[i]);
            mu[i] = friction_->mu(I[i]);
        }
    }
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
    phase_(U.mesh(), viscosityProperties),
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
    lengthScale_(0),
    writeFields_(false),
    pName_("p"),
    rheology_(rheologyType::druckerPrager),
    friction_(),
    nu_
    (
        IOobject
        (
            name,
            U_.time().timeName(),
            U_.db(),
            IOobject::READ_IF_PRESENT,
            IOobject::AUTO_WRITE
        ),
        U_.mesh(),
        dimensionedScalar(dimViscosity, Zero)
    ),
    history_(),
    relaxation_(),
    pe_(),
    q0_(),
    yielded_(),
    pEff_(),
    inertialNumber_(),
    muI_()
{
    readCoeffs();
    makeFields();

    // A restart goes on from the written nu, the relaxed one its last
    // iteration used; otherwise nu starts unrelaxed from eq 2
    const tmp<volScalarField> tnu = calcNu();
    if (!written(name))
    {
        nu_ = tnu;
    }

    Info<< "DruckerPragerCap: state " << stateTypeNames[state_]
        << ", cap " << (capOn() ? "on" : "off")
        << ", rhoB " << rhoB_ << " kg/m3, tanPhiBeta " << tanPhiBeta_
        << ", d0 " << d0_ << " Pa, md " << md_
        << ", nuMax " << nuMax_ << " m2/s" << endl;
    if (friction_.valid())
    {
        Info<< "DruckerPragerCap: rheology muI, mu_s "
            << tanPhiBeta_/Foam::sqrt(3.0) << ", regularisation "
            << muIFriction::regularisationTypeNames
               [
                   friction_->regularisation()
               ]
            << ", I_1 " << friction_->I1() << ", alphaReg "
            << friction_->alphaReg() << ", A_- " << friction_->A() << endl;
    }
    if (phase_.twoPhase())
    {
        Info<< "DruckerPragerCap: phase " << viscosityProperties.dictName()
            << " of a mixture" << endl;
    }
}


// * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * * //

void Foam::viscosityModels::DruckerPragerCap::correct()
{
    if (history_.valid())
    {
        history_->update(pressurePa());
    }

    relaxation_->relax(nu_, calcNu());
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
