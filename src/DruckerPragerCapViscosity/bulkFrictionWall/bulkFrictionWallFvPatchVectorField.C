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

#include "bulkFrictionWallFvPatchVectorField.H"
#include "addToRunTimeSelectionTable.H"
#include "volFields.H"
#include "IOdictionary.H"
#include "powderPhase.H"

// * * * * * * * * * * * * * Private Member Functions  * * * * * * * * * * * //

void Foam::bulkFrictionWallFvPatchVectorField::check
(
    const dictionary& dict
) const
{
    auto bad = [&dict](const char* key, scalar value, const char* expected)
    {
        FatalIOErrorInFunction(dict)
            << "bulkFrictionWall: keyword " << key << " = " << value
            << " is out of range: expected " << expected
            << exit(FatalIOError);
    };

    if (!(mu_ >= 0)) bad("mu", mu_, ">= 0");
    if (!(adhesion_ >= 0)) bad("adhesion", adhesion_, ">= 0");
    if (dict.found("rhoB") && !(rhoB_ > 0)) bad("rhoB", rhoB_, "> 0");
    if (!(uSlip_ > 0)) bad("uSlip", uSlip_, "> 0");
    if (!(relax_ > 0 && relax_ <= 1)) bad("relax", relax_, "> 0 and <= 1");
}


bool Foam::bulkFrictionWallFvPatchVectorField::readNormalStress
(
    const dictionary& dict
)
{
    const word kind(dict.getOrDefault<word>("normalStress", "pressure"));
    if (kind != "pressure" && kind != "total")
    {
        FatalIOErrorInFunction(dict)
            << "bulkFrictionWall: keyword normalStress = " << kind
            << ": expected pressure or total" << exit(FatalIOError);
    }
    return kind == "total";
}


const Foam::dictionary*
Foam::bulkFrictionWallFvPatchVectorField::mixturePhase() const
{
    const IOdictionary* transport =
        db().cfindObject<IOdictionary>("transportProperties");
    if (!transport || !transport->found("phases"))
    {
        return nullptr;
    }

    // The powder: the given phase, else the one whose viscosity is
    // DruckerPragerCap
    const wordList phases(transport->get<wordList>("phases"));
    word powder(phaseName_);
    if (powder.empty())
    {
        for (const word& phase : phases)
        {
            const dictionary* d = transport->findDict(phase);
            if
            (
                d
             && d->getOrDefault<word>("transportModel", word::null)
             == "DruckerPragerCap"
            )
            {
                if (!powder.empty())
                {
                    powder.clear();
                    break;
                }
                powder = phase;
            }
        }
    }
    if (powder.empty() || !phases.found(powder) || !transport->isDict(powder))
    {
        FatalErrorInFunction
            << "bulkFrictionWall: patch " << patch().name() << " of field "
            << internalField().name() << ": keyword phase = "
            << (phaseName_.empty() ? word("(none)") : phaseName_)
            << " with the mixture's phases " << phases << ": expected one of "
            << "them (without it, exactly one phase whose transportModel is "
            << "DruckerPragerCap)" << exit(FatalError);
    }
    return &transport->subDict(powder);
}


Foam::scalar Foam::bulkFrictionWallFvPatchVectorField::rhoB() const
{
    const dictionary* phase = mixturePhase();
    if (phase)
    {
        // The mixture's density of the powder phase is the bulk density
        const scalar rho =
            dimensionedScalar("rho", dimDensity, *phase).value();
        if (rhoB_ > 0 && mag(rhoB_ - rho) > 1e-12*rho)
        {
            FatalErrorInFunction
                << "bulkFrictionWall: patch " << patch().name()
                << " of field " << internalField().name() << ": keyword rhoB = "
                << rhoB_ << " differs from the phase's rho = " << rho
                << " (" << phase->name() << "): expected the same bulk "
                << "density (or rhoB left out)" << exit(FatalError);
        }
        return rho;
    }

    if (rhoB_ > 0)
    {
        return rhoB_;
    }

    const IOdictionary* transport =
        db().cfindObject<IOdictionary>("transportProperties");
    word coeffsName("Coeffs");
    if (transport)
    {
        coeffsName =
            transport->getOrDefault<word>("transportModel", word::null)
          + "Coeffs";
        const dictionary& coeffs = transport->optionalSubDict(coeffsName);
        if (coeffs.found("rhoB"))
        {
            return coeffs.get<scalar>("rhoB");
        }
    }

    FatalErrorInFunction
        << "bulkFrictionWall: patch " << patch().name() << " of field "
        << internalField().name() << " has no keyword rhoB and "
        << "transportProperties has no " << coeffsName << "/rhoB: expected "
        << "rhoB in one of them" << exit(FatalError);

    return 0;
}


void Foam::bulkFrictionWallFvPatchVectorField::mixtureStress
(
    const dictionary& phaseDict,
    scalarField& sigmaN,
    scalarField& rhoW,
    scalarField& w
) const
{
    const label patchi = patch().index();
    powderPhase powder(patch().boundaryMesh().mesh(), phaseDict);
    powder.read(phaseDict.optionalSubDict("DruckerPragerCapCoeffs"));

    // The density of the momentum equation's stress term on the wall faces
    if (db().foundObject<volScalarField>(rhoName_))
    {
        rhoW = db().lookupObject<volScalarField>(rhoName_).boundaryField()[patchi];
    }

    // The powder's effective pressure p' = p - rhoAmbient gh - pAmbient,
    // kinematic with the faces' density
    if (db().foundObject<volScalarField>(pName_))
    {
        const volScalarField& p = db().lookupObject<volScalarField>(pName_);
        if (p.dimensions() != dimPressure)
        {
            FatalErrorInFunction
                << "bulkFrictionWall: patch " << patch().name() << ": field "
                << pName_ << " of a mixture has dimensions " << p.dimensions()
                << ": expected a pressure [Pa] (interFoam's p)"
                << exit(FatalError);
        }
        sigmaN = powder.effectivePressure(patchi, p.boundaryField()[patchi]);
        sigmaN /= rhoW;
    }

    // The friction only where there is powder, as its yield stress
    w = powder.yieldFraction(patchi);
}


bool Foam::bulkFrictionWallFvPatchVectorField::rhoBKnown() const
{
    return rhoB_ > 0 || db().foundObject<IOdictionary>("transportProperties");
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::bulkFrictionWallFvPatchVectorField::bulkFrictionWallFvPatchVectorField
(
    const fvPatch& p,
    const DimensionedField<vector, volMesh>& iF
)
:
    directionMixedFvPatchVectorField(p, iF),
    mu_(0),
    adhesion_(0),
    rhoB_(0),
    uSlip_(1e-4),
    relax_(1),
    totalNormalStress_(false),
    pName_("p"),
    nuName_("nu"),
    rhoName_("rho"),
    phaseName_(word::null),
    traction_(p.size(), Zero)
{
    refValue() = Zero;
    refGrad() = Zero;
    valueFraction() = sqr(patch().nf());
}


Foam::bulkFrictionWallFvPatchVectorField::bulkFrictionWallFvPatchVectorField
(
    const fvPatch& p,
    const DimensionedField<vector, volMesh>& iF,
    const dictionary& dict
)
:
    directionMixedFvPatchVectorField(p, iF),
    mu_(dict.get<scalar>("mu")),
    adhesion_(dict.getOrDefault<scalar>("adhesion", 0)),
    rhoB_(dict.getOrDefault<scalar>("rhoB", 0)),
    uSlip_(dict.getOrDefault<scalar>("uSlip", 1e-4)),
    relax_(dict.getOrDefault<scalar>("relax", 1)),
    totalNormalStress_(readNormalStress(dict)),
    pName_(dict.getOrDefault<word>("pName", "p")),
    nuName_(dict.getOrDefault<word>("nuName", "nu")),
    rhoName_(dict.getOrDefault<word>("rhoName", "rho")),
    phaseName_(dict.getOrDefault<word>("phase", word::null)),
    traction_(p.size(), Zero)
{
    check(dict);

    if (dict.found("traction"))
    {
        traction_ = vectorField("traction", dict, p.size());
    }

    refValue() = Zero;
    refGrad() = Zero;
    valueFraction() = sqr(patch().nf());

    if (dict.found("value"))
    {
        fvPatchVectorField::operator=(vectorField("value", dict, p.size()));
    }
    else if (rhoBKnown())
    {
        evaluate();
    }
    else
    {
        // Read before the transport model that gives rhoB: the tangential
        // velocity of the wall cells, without traction
        const vectorField n(patch().nf());
        const vectorField Uc(patchInternalField());
        fvPatchVectorField::operator=(Uc - n*(n & Uc));
    }
}


Foam::bulkFrictionWallFvPatchVectorField::bulkFrictionWallFvPatchVectorField
(
    const bulkFrictionWallFvPatchVectorField& ptf,
    const fvPatch& p,
    const DimensionedField<vector, volMesh>& iF,
    const fvPatchFieldMapper& mapper
)
:
    directionMixedFvPatchVectorField(ptf, p, iF, mapper),
    mu_(ptf.mu_),
    adhesion_(ptf.adhesion_),
    rhoB_(ptf.rhoB_),
    uSlip_(ptf.uSlip_),
    relax_(ptf.relax_),
    totalNormalStress_(ptf.totalNormalStress_),
    pName_(ptf.pName_),
    nuName_(ptf.nuName_),
    rhoName_(ptf.rhoName_),
    phaseName_(ptf.phaseName_),
    traction_(mapper(ptf.traction_))
{}


Foam::bulkFrictionWallFvPatchVectorField::bulkFrictionWallFvPatchVectorField
(
    const bulkFrictionWallFvPatchVectorField& ptf
)
:
    directionMixedFvPatchVectorField(ptf),
    mu_(ptf.mu_),
    adhesion_(ptf.adhesion_),
    rhoB_(ptf.rhoB_),
    uSlip_(ptf.uSlip_),
    relax_(ptf.relax_),
    totalNormalStress_(ptf.totalNormalStress_),
    pName_(ptf.pName_),
    nuName_(ptf.nuName_),
    rhoName_(ptf.rhoName_),
    phaseName_(ptf.phaseName_),
    traction_(ptf.traction_)
{}


Foam::bulkFrictionWallFvPatchVectorField::bulkFrictionWallFvPatchVectorField
(
    const bulkFrictionWallFvPatchVectorField& ptf,
    const DimensionedField<vector, volMesh>& iF
)
:
    directionMixedFvPatchVectorField(ptf, iF),
    mu_(ptf.mu_),
    adhesion_(ptf.adhesion_),
    rhoB_(ptf.rhoB_),
    uSlip_(ptf.uSlip_),
    relax_(ptf.relax_),
    totalNormalStress_(ptf.totalNormalStress_),
    pName_(ptf.pName_),
    nuName_(ptf.nuName_),
    rhoName_(ptf.rhoName_),
    phaseName_(ptf.phaseName_),
    traction_(ptf.traction_)
{}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

void Foam::bulkFrictionWallFvPatchVectorField::autoMap
(
    const fvPatchFieldMapper& m
)
{
    directionMixedFvPatchVectorField::autoMap(m);
    traction_.autoMap(m);
}


void Foam::bulkFrictionWallFvPatchVectorField::rmap
(
    const fvPatchVectorField& ptf,
    const labelList& addr
)
{
    directionMixedFvPatchVectorField::rmap(ptf, addr);
    const auto& fptf = refCast<const bulkFrictionWallFvPatchVectorField>(ptf);
    traction_.rmap(fptf.traction_, addr);
}


void Foam::bulkFrictionWallFvPatchVectorField::boundTraction
(
    const scalarField& k,
    const vectorField& Uct
)
{
    // The face's tangential velocity u_f = u_c + t/k (k = nu_w deltaCoeffs) of
    // the relaxed traction t must lie between rest and the cell's velocity: a
    // friction wall only brakes. The relaxed traction was computed with the
    // last nu_w; where nu_w has since fallen by orders (the powder unloaded at
    // the wall, its yield stress near zero) the old traction over the new nu_w
    // would throw the face velocity, and the run, to infinity. Such a face
    // gets the traction of its bounded velocity (no slip at worst).
    forAll(traction_, facei)
    {
        const vector& uc = Uct[facei];
        const scalar u2 = magSqr(uc);
        const vector uf(uc + traction_[facei]/k[facei]);
        const scalar f = u2 > VSMALL ? (uf & uc)/u2 : 0;
        if (f < 0 || f > 1 || magSqr(uf - f*uc) > u2)
        {
            traction_[facei] = k[facei]*(min(max(f, scalar(0)), scalar(1)) - 1)*uc;
        }
    }
}


void Foam::bulkFrictionWallFvPatchVectorField::updateCoeffs()
{
    if (updated())
    {
        return;
    }

    const vectorField n(patch().nf());
    const label patchi = patch().index();
    const scalar rhoB = this->rhoB();

    // Normal stress at the wall, kinematic [m2/s2]: sigma_n/rho; rho is rhoB,
    // in a mixture the faces' density (w the faces' yield fraction)
    scalarField sigmaN(patch().size(), Zero);
    scalarField rhoW(patch().size(), rhoB);
    scalarField w(patch().size(), scalar(1));
    const dictionary* phaseDict = mixturePhase();
    if (phaseDict)
    {
        mixtureStress(*phaseDict, sigmaN, rhoW, w);
    }
    else if (db().foundObject<volScalarField>(pName_))
    {
        const volScalarField& p = db().lookupObject<volScalarField>(pName_);
        sigmaN = p.boundaryField()[patchi];
        if (p.dimensions() == dimPressure)
        {
            sigmaN /= rhoB;
        }
    }

    // Laminar viscosity on the wall faces
    scalarField nuW(patch().size(), 1);
    if (db().foundObject<volScalarField>(nuName_))
    {
        nuW = db().lookupObject<volScalarField>(nuName_).boundaryField()[patchi];
    }
    nuW = max(nuW, SMALL);

    // Tangential velocity of the wall cells
    const vectorField Uc(patchInternalField());
    const scalarField& deltaCoeffs = patch().deltaCoeffs();
    if (totalNormalStress_)
    {
        // sigma_n = p - 2 nu D_nn, D_nn = (0 - Uc.n) deltaCoeffs across the half
        // cell to the wall (no flow through it)
        sigmaN += 2*nuW*deltaCoeffs*(n & Uc);
    }
    const vectorField Uct(Uc - n*(n & Uc));
    const scalarField magUct(mag(Uct));

    // Full friction tau_w = w (mu max(sigma_n, 0) + a_w) (kinematic) and the
    // velocity jump it makes across the half cell to the wall, a = tau_w/(nu delta)
    scalarField tauW(mu_*max(sigmaN, scalar(0)) + adhesion_/rhoW);
    if (phaseDict)
    {
        tauW *= w;
    }
    const scalarField jump(tauW/(nuW*deltaCoeffs));

    // Sliding velocity of the wall face, solved with the traction consistent:
    // regularised, |u_w| <= uSlip: traction tau_w u_w/uSlip, u_w = u_c/(1 + a/uSlip);
    // sliding: traction tau_w against u_w, u_w = u_c (1 - a/|u_c|)
    vectorField Uw(patch().size(), Zero);
    forAll(Uw, facei)
    {
        const scalar a = jump[facei];
        if (magUct[facei] <= uSlip_ + a)
        {
            Uw[facei] = Uct[facei]/(1 + a/uSlip_);
        }
        else
        {
            Uw[facei] = Uct[facei]*(1 - a/magUct[facei]);
        }
    }

    // Traction on the material, nu_w dU_t/dn (kinematic, under-relaxed)
    const vectorField tractionNew(nuW*deltaCoeffs*(Uw - Uct));
    traction_ = relax_*tractionNew + (1 - relax_)*traction_;
    boundTraction(nuW*deltaCoeffs, Uct);

    refValue() = Zero;
    refGrad() = traction_/nuW;
    valueFraction() = sqr(n);

    directionMixedFvPatchVectorField::updateCoeffs();
}


void Foam::bulkFrictionWallFvPatchVectorField::write(Ostream& os) const
{
    fvPatchVectorField::write(os);
    os.writeEntry("mu", mu_);
    os.writeEntry("adhesion", adhesion_);
    os.writeEntryIfDifferent<scalar>("rhoB", 0, rhoB_);
    os.writeEntry("uSlip", uSlip_);
    os.writeEntry("relax", relax_);
    if (totalNormalStress_)
    {
        os.writeEntry("normalStress", word("total"));
    }
    os.writeEntryIfDifferent<word>("pName", "p", pName_);
    os.writeEntryIfDifferent<word>("nuName", "nu", nuName_);
    os.writeEntryIfDifferent<word>("rhoName", "rho", rhoName_);
    os.writeEntryIfDifferent<word>("phase", word::null, phaseName_);
    traction_.writeEntry("traction", os);
    writeEntry("value", os);
}


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{
    makePatchTypeField
    (
        fvPatchVectorField,
        bulkFrictionWallFvPatchVectorField
    );
}

// ************************************************************************* //
