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

#include "bulkCoulombWallDisplacementFvPatchVectorField.H"
#include "addToRunTimeSelectionTable.H"
#include "volFields.H"

// * * * * * * * * * * * * * Private Member Functions  * * * * * * * * * * * //

void Foam::bulkCoulombWallDisplacementFvPatchVectorField::check
(
    const dictionary& dict
) const
{
    auto bad = [&dict](const char* key, scalar value, const char* expected)
    {
        FatalIOErrorInFunction(dict)
            << "bulkCoulombWallDisplacement: keyword " << key << " = " << value
            << " is out of range: expected " << expected
            << exit(FatalIOError);
    };

    if (!(mu_ >= 0)) bad("mu", mu_, ">= 0");
    if (!(adhesion_ >= 0)) bad("adhesion", adhesion_, ">= 0 Pa");
    if (!(relax_ > 0 && relax_ <= 1)) bad("relax", relax_, "> 0 and <= 1");
}


Foam::tmp<Foam::vectorField>
Foam::bulkCoulombWallDisplacementFvPatchVectorField::tangential
(
    const vectorField& v
) const
{
    const vectorField n(patch().nf());
    return v - n*(n & v);
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::bulkCoulombWallDisplacementFvPatchVectorField::
bulkCoulombWallDisplacementFvPatchVectorField
(
    const fvPatch& p,
    const DimensionedField<vector, volMesh>& iF
)
:
    directionMixedFvPatchVectorField(p, iF),
    mu_(0),
    adhesion_(0),
    relax_(0.5),
    sigmaName_("sigma"),
    KName_("impK"),
    curTimeIndex_(-1),
    stepValue_(p.size(), Zero),
    traction_(p.size(), Zero),
    sigmaN_(p.size(), Zero),
    stick_(p.size(), Zero)
{
    refValue() = Zero;
    refGrad() = Zero;
    valueFraction() = sqr(patch().nf());
}


Foam::bulkCoulombWallDisplacementFvPatchVectorField::
bulkCoulombWallDisplacementFvPatchVectorField
(
    const fvPatch& p,
    const DimensionedField<vector, volMesh>& iF,
    const dictionary& dict
)
:
    directionMixedFvPatchVectorField(p, iF),
    mu_(dict.get<scalar>("mu")),
    adhesion_(dict.getOrDefault<scalar>("adhesion", 0)),
    relax_(dict.getOrDefault<scalar>("relax", 0.5)),
    sigmaName_(dict.getOrDefault<word>("sigmaName", "sigma")),
    KName_(dict.getOrDefault<word>("KName", "impK")),
    curTimeIndex_(-1),
    stepValue_(p.size(), Zero),
    traction_(p.size(), Zero),
    sigmaN_(p.size(), Zero),
    stick_(p.size(), Zero)
{
    check(dict);

    if (dict.found("stepValue"))
    {
        stepValue_ = vectorField("stepValue", dict, p.size());
    }

    refValue() = Zero;
    refGrad() = Zero;
    valueFraction() = sqr(patch().nf());

    if (dict.found("value"))
    {
        fvPatchVectorField::operator=(vectorField("value", dict, p.size()));
    }
    else
    {
        fvPatchVectorField::operator=(patchInternalField());
    }
}


Foam::bulkCoulombWallDisplacementFvPatchVectorField::
bulkCoulombWallDisplacementFvPatchVectorField
(
    const bulkCoulombWallDisplacementFvPatchVectorField& ptf,
    const fvPatch& p,
    const DimensionedField<vector, volMesh>& iF,
    const fvPatchFieldMapper& mapper
)
:
    directionMixedFvPatchVectorField(ptf, p, iF, mapper),
    mu_(ptf.mu_),
    adhesion_(ptf.adhesion_),
    relax_(ptf.relax_),
    sigmaName_(ptf.sigmaName_),
    KName_(ptf.KName_),
    curTimeIndex_(-1),
    stepValue_(mapper(ptf.stepValue_)),
    traction_(mapper(ptf.traction_)),
    sigmaN_(mapper(ptf.sigmaN_)),
    stick_(mapper(ptf.stick_))
{}


Foam::bulkCoulombWallDisplacementFvPatchVectorField::
bulkCoulombWallDisplacementFvPatchVectorField
(
    const bulkCoulombWallDisplacementFvPatchVectorField& ptf
)
:
    directionMixedFvPatchVectorField(ptf),
    mu_(ptf.mu_),
    adhesion_(ptf.adhesion_),
    relax_(ptf.relax_),
    sigmaName_(ptf.sigmaName_),
    KName_(ptf.KName_),
    curTimeIndex_(-1),
    stepValue_(ptf.stepValue_),
    traction_(ptf.traction_),
    sigmaN_(ptf.sigmaN_),
    stick_(ptf.stick_)
{}


Foam::bulkCoulombWallDisplacementFvPatchVectorField::
bulkCoulombWallDisplacementFvPatchVectorField
(
    const bulkCoulombWallDisplacementFvPatchVectorField& ptf,
    const DimensionedField<vector, volMesh>& iF
)
:
    directionMixedFvPatchVectorField(ptf, iF),
    mu_(ptf.mu_),
    adhesion_(ptf.adhesion_),
    relax_(ptf.relax_),
    sigmaName_(ptf.sigmaName_),
    KName_(ptf.KName_),
    curTimeIndex_(-1),
    stepValue_(ptf.stepValue_),
    traction_(ptf.traction_),
    sigmaN_(ptf.sigmaN_),
    stick_(ptf.stick_)
{}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

Foam::label Foam::bulkCoulombWallDisplacementFvPatchVectorField::nStick() const
{
    return returnReduce(label(sum(stick_) + 0.5), sumOp<label>());
}


void Foam::bulkCoulombWallDisplacementFvPatchVectorField::startStep()
{
    stepValue_ = tangential(*this);
}


void Foam::bulkCoulombWallDisplacementFvPatchVectorField::autoMap
(
    const fvPatchFieldMapper& m
)
{
    directionMixedFvPatchVectorField::autoMap(m);
    stepValue_.autoMap(m);
    traction_.autoMap(m);
    sigmaN_.autoMap(m);
    stick_.autoMap(m);
}


void Foam::bulkCoulombWallDisplacementFvPatchVectorField::rmap
(
    const fvPatchVectorField& ptf,
    const labelList& addr
)
{
    directionMixedFvPatchVectorField::rmap(ptf, addr);
    const auto& cptf =
        refCast<const bulkCoulombWallDisplacementFvPatchVectorField>(ptf);
    stepValue_.rmap(cptf.stepValue_, addr);
    traction_.rmap(cptf.traction_, addr);
    sigmaN_.rmap(cptf.sigmaN_, addr);
    stick_.rmap(cptf.stick_, addr);
}


void Foam::bulkCoulombWallDisplacementFvPatchVectorField::updateCoeffs()
{
    if (updated())
    {
        return;
    }
    if (curTimeIndex_ == db().time().timeIndex())
    {
        // Updated in this iteration already: keep the coefficients
        directionMixedFvPatchVectorField::updateCoeffs();
        return;
    }
    curTimeIndex_ = db().time().timeIndex();

    const label patchi = patch().index();
    const vectorField n(patch().nf());
    const scalarField& delta = patch().deltaCoeffs();

    // Implicit stiffness of the solver on the faces [Pa]
    scalarField K(patch().size(), 1);
    if (db().foundObject<volScalarField>(KName_))
    {
        K = db().lookupObject<volScalarField>(KName_).boundaryField()[patchi];
    }

    // Traction of the current stress on the material, sigma.n [Pa]
    vectorField t(patch().size(), Zero);
    if (db().foundObject<volSymmTensorField>(sigmaName_))
    {
        const volSymmTensorField& sigma =
            db().lookupObject<volSymmTensorField>(sigmaName_);
        t = n & sigma.boundaryField()[patchi];
    }
    sigmaN_ = -(n & t);
    traction_ = tangential(t);

    // Wall yield locus
    const scalarField tauW(mu_*max(sigmaN_, scalar(0)) + adhesion_);

    const vectorField Dc(tangential(patchInternalField()));
    const vectorField Dw(tangential(*this));

    symmTensorField vf(sqr(n));
    vectorField rv(patch().size(), Zero);
    vectorField rg(patch().size(), Zero);

    forAll(Dw, facei)
    {
        const scalar kd = K[facei]*delta[facei];

        // Face displacement without traction, and the friction's reach
        const vector b = Dw[facei] - traction_[facei]/kd;
        const scalar a = tauW[facei]/kd;
        const vector rel = stepValue_[facei] - b;
        const scalar magRel = mag(rel);

        if (a > 0 && magRel <= a)
        {
            // Stick: the face stays where the step started (fixed value)
            stick_[facei] = 1;
            vf[facei] = symmTensor::I;
            rv[facei] = stepValue_[facei];
        }
        else
        {
            // Slide: the traction tau_w against the slip
            stick_[facei] = 0;
            const vector slid =
                magRel > VSMALL ? vector(b + a*rel/magRel) : b;
            const vector face = Dw[facei] + relax_*(slid - Dw[facei]);
            rg[facei] = (face - Dc[facei])*delta[facei];
        }
    }

    refValue() = rv;
    refGrad() = rg;
    valueFraction() = vf;

    directionMixedFvPatchVectorField::updateCoeffs();
}


void Foam::bulkCoulombWallDisplacementFvPatchVectorField::write
(
    Ostream& os
) const
{
    fvPatchVectorField::write(os);
    os.writeEntry("mu", mu_);
    os.writeEntry("adhesion", adhesion_);
    os.writeEntry("relax", relax_);
    os.writeEntryIfDifferent<word>("sigmaName", "sigma", sigmaName_);
    os.writeEntryIfDifferent<word>("KName", "impK", KName_);
    stepValue_.writeEntry("stepValue", os);
    sigmaN_.writeEntry("sigmaN", os);
    traction_.writeEntry("traction", os);
    writeEntry("value", os);
}


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{
    makePatchTypeField
    (
        fvPatchVectorField,
        bulkCoulombWallDisplacementFvPatchVectorField
    );
}

// ************************************************************************* //
