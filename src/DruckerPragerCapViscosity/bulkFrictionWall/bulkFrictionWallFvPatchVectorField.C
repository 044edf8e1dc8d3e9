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


Foam::scalar Foam::bulkFrictionWallFvPatchVectorField::rhoB() const
{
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


void Foam::bulkFrictionWallFvPatchVectorField::updateCoeffs()
{
    if (updated())
    {
        return;
    }

    const vectorField n(patch().nf());
    const label patchi = patch().index();
    const scalar rhoB = this->rhoB();

    // Normal stress at the wall, kinematic [m2/s2]: sigma_n/rhoB = p/rhoB
    scalarField sigmaN(patch().size(), Zero);
    if (db().foundObject<volScalarField>(pName_))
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

    // Full friction tau_w = mu max(sigma_n, 0) + a_w (kinematic) and the
    // velocity jump it makes across the half cell to the wall, a = tau_w/(nu delta)
    const scalarField tauW(mu_*max(sigmaN, scalar(0)) + adhesion_/rhoB);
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
